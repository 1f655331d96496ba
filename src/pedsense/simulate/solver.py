"""Run a :class:`Scenario`: pedestrian-footbridge interaction with Newmark-beta.

Two solvers share one kernel (:mod:`pedsense.simulate.kernels`):

``coupled``
    Pedestrian DOFs assembled with the bridge at every step and solved in one
    go (no iteration); the contact velocity includes the convective term.
``iterative``
    The paper's uncoupled scheme (§2.3): bridge and pedestrians are solved
    separately and the contact force is iterated at each step until two
    consecutive iterates differ by at most ``tolerance_N + relative_tolerance*|F|``
    (the paper's 1e-2 N by default), with ``max_iterations`` as a guard.

The integration step is independent of the output rate (see
:meth:`Scenario.resolved_time_step_s`); outputs are sampled at the phone rate.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from numbers import Integral, Real
from typing import Any

import numpy as np

from pedsense.errors import InputError
from pedsense.model.bridge import Footbridge
from pedsense.model.coupled_modes import coupled_modes
from pedsense.model.excitation import add_measurement_noise, ambient_forces
from pedsense.model.pedestrians import (
    BiodynamicSDOF,
    jumping_force,
    standing_sdof,
    walking_force,
    walking_sdof,
)
from pedsense.recordings.recording import Recording
from pedsense.simulate.kernels import run_kernel
from pedsense.simulate.newmark import highest_omega_rad_s, newmark_instability
from pedsense.simulate.scenario import JumpingConfig, Scenario, StandingConfig, WalkingConfig

N_TRUTH_MODES = 5


@dataclass(frozen=True, eq=False)
class Simulation:
    """What came out of a run. Sign conventions differ by field (SI units throughout):

    **Upward positive**: ``pedestrian_acceleration_mps2``,
    ``pedestrian_acceleration_clean_mps2``, ``bridge_displacement_m`` and
    ``bridge_acceleration_mps2`` (what a phone or a sensor on the deck would read).

    **Downward positive** (the solver's own convention, passed through unflipped):
    ``contact_force_N`` (the force on the bridge), ``modal_displacement`` and
    ``modal_velocity`` (mass-normalised modal coordinates), and
    ``pedestrian_displacement_m`` and ``pedestrian_velocity_mps`` (the body mass,
    from static equilibrium).

    ``pedestrian_acceleration_mps2[i]`` is what pedestrian ``i``'s phone would
    record (absolute vertical acceleration of the body mass, gravity removed,
    measurement noise added when the scenario asks for it); :meth:`recording` wraps it as a
    :class:`Recording`.

    Shapes (n output samples, P pedestrians, S stations, all FE modes): ``time_s`` (n,);
    the ``pedestrian_*`` arrays, ``contact_force_N`` (P, n), ``pedestrian_position_m`` NaN
    while off the span; ``bridge_displacement_m`` and ``bridge_acceleration_mps2`` (S, n) at
    ``stations_m`` (S,); ``modal_displacement`` and ``modal_velocity`` (n, modes).

    ``truth``: ``bridge_frequencies_hz`` (FE, the first five) and ``analytic_frequencies_hz``
    (continuous beam), ``modal_damping_ratios``, per pedestrian ``pedestrians`` (activity,
    body mass and model, position or gait); ``coupled_frequencies_hz`` and
    ``coupled_undamped_frequencies_hz`` (first three; ``None`` when nobody stands or jumps)
    and, when somebody does, ``coupled_damping_ratios``: the bridge with the standing and
    jumping pedestrians on it (:func:`pedsense.model.coupled_modes`; walkers left out).
    ``solver_info``: the solver, integration step, sub-steps per sample, iterations.
    """

    scenario: Scenario
    time_s: np.ndarray
    pedestrian_acceleration_mps2: np.ndarray  # (P, n)
    pedestrian_acceleration_clean_mps2: np.ndarray  # (P, n), before measurement noise
    pedestrian_position_m: np.ndarray  # (P, n); NaN while off the span
    contact_force_N: np.ndarray  # (P, n), force on the bridge, downward positive
    stations_m: np.ndarray  # (S,)
    bridge_displacement_m: np.ndarray  # (S, n), upward positive
    bridge_acceleration_mps2: np.ndarray  # (S, n), upward positive
    modal_displacement: np.ndarray  # (n, modes), downward positive, mass-normalised
    modal_velocity: np.ndarray  # (n, modes), downward positive
    pedestrian_displacement_m: np.ndarray  # (P, n), downward positive, from static equilibrium
    pedestrian_velocity_mps: np.ndarray  # (P, n), downward positive
    pedestrian_models: tuple[BiodynamicSDOF, ...]
    truth: dict[str, Any] = field(default_factory=dict)
    solver_info: dict[str, Any] = field(default_factory=dict)

    @property
    def sample_rate_hz(self) -> float:
        """The output (phone) sample rate, Hz: ``scenario.simulation.sample_rate_hz``."""
        return self.scenario.simulation.sample_rate_hz

    def recording(self, index: int = 0) -> Recording:
        """Pedestrian ``index``'s phone signal as a :class:`Recording` (with the truth in metadata)."""
        if not (0 <= index < len(self.pedestrian_models)):
            raise InputError(f"no pedestrian {index}; the scenario has {len(self.pedestrian_models)}")
        return Recording(
            time_s=self.time_s,
            acceleration_mps2=self.pedestrian_acceleration_mps2[index],
            sample_rate_hz=self.sample_rate_hz,
            metadata={
                "format": "simulation",
                "vertical_method": "simulated (exact vertical)",
                **self.truth["pedestrians"][index],
                "span_m": self.scenario.bridge.length_m,
                "bridge_mass_per_length_kgm": self.scenario.bridge.mass_per_length_kgm,
                "bridge_frequencies_hz": self.truth["bridge_frequencies_hz"],
            },
            provenance={"source": "simulation", "solver": self.solver_info["solver"]},
        )

    def detail_columns(self) -> dict[str, np.ndarray]:
        """Named time series beyond the phone signals: positions, contact forces, stations."""
        cols: dict[str, np.ndarray] = {}
        for i in range(len(self.pedestrian_models)):
            cols[f"pedestrian_{i + 1}_position_m"] = self.pedestrian_position_m[i]
            cols[f"pedestrian_{i + 1}_contact_force_N"] = self.contact_force_N[i]
        for j, x in enumerate(self.stations_m):
            cols[f"bridge_{x:g}m_displacement_m"] = self.bridge_displacement_m[j]
            cols[f"bridge_{x:g}m_acceleration_mps2"] = self.bridge_acceleration_mps2[j]
        return cols

    def sidecar(self) -> dict[str, Any]:
        """JSON-ready description: the scenario, the truth and how it was solved."""
        return {
            "scenario": self.scenario.to_dict(),
            "bridge": {"length_m": self.scenario.bridge.length_m,
                       "mass_per_length_kgm": self.scenario.bridge.mass_per_length_kgm},
            "truth": {k: v for k, v in self.truth.items() if k != "pedestrians"},
            "pedestrians": self.truth["pedestrians"],
            "solver": self.solver_info,
        }


def _pedestrian_model(p) -> BiodynamicSDOF:
    if isinstance(p, WalkingConfig):
        return walking_sdof(p.mass_kg, p.resolved_pacing_hz)
    return standing_sdof(p.mass_kg)


def _trajectories(
    scenario: Scenario, t: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Position, velocity, on-span flag and external force of every pedestrian at times ``t``."""
    span = scenario.bridge.length_m
    npd = len(scenario.pedestrians)
    x = np.zeros((npd, t.size))
    v = np.zeros((npd, t.size))
    on = np.zeros((npd, t.size), dtype=np.bool_)
    f = np.zeros((npd, t.size))
    for i, p in enumerate(scenario.pedestrians):
        if isinstance(p, StandingConfig | JumpingConfig):
            x[i] = p.position_m
            on[i] = True
            if isinstance(p, JumpingConfig):
                f[i] = jumping_force(t, p.mass_kg, p.jump_start_s, p.jumps, p.jumping_hz)
        else:
            start = p.start_m if p.start_m is not None else (0.0 if p.direction == 1 else span)
            speed = p.direction * p.resolved_speed_mps
            rel = t - p.start_time_s
            xi = start + speed * rel
            on[i] = (rel >= 0) & (xi >= 0) & (xi <= span)
            x[i] = np.clip(xi, 0.0, span)
            v[i] = np.where(on[i], speed, 0.0)
            harm = tuple((float(a), float(ph)) for a, ph in p.force_harmonics)
            f[i] = np.where(on[i], walking_force(rel, p.mass_kg, p.resolved_pacing_hz, harm), 0.0)
    return x, v, on, f


@dataclass(frozen=True, eq=False)
class Agent:
    """One body on the bridge, sampled at every integration step ``k * dt``.

    ``model`` ``None`` is a pure moving force (no body dynamics). Positions in
    m, ``velocity_mps`` signed dx/dt (the convective term), ``on_span`` where the
    body touches the bridge, ``force_N`` its external force (downward).
    """

    model: BiodynamicSDOF | None
    position_m: np.ndarray
    velocity_mps: np.ndarray
    on_span: np.ndarray
    force_N: np.ndarray


@dataclass(frozen=True, eq=False)
class IntegrationResult:
    """Raw kernel output at the output samples (downward positive)."""

    modal_displacement: np.ndarray  # (n_out, modes)
    modal_velocity: np.ndarray
    pedestrian_displacement_m: np.ndarray  # (P, n_out)
    pedestrian_velocity_mps: np.ndarray
    pedestrian_acceleration: np.ndarray
    contact_force_N: np.ndarray
    station_displacement_m: np.ndarray  # (S, n_out)
    station_acceleration_mps2: np.ndarray
    info: dict[str, Any]


def anti_alias_sample(fine: np.ndarray, substeps: int) -> np.ndarray:
    """Low-pass rows of ``fine`` (sampled every step) and keep every ``substeps``-th sample.

    A linear-phase FIR (Kaiser window) passes up to 0.4 of the output rate
    within 0.1 % and stops 60 dB from the output Nyquist on, like the digital
    low-pass of a phone accelerometer; applied zero-phase (centred), so the
    retained content is not delayed. Without it, every FE mode above the
    output Nyquist (mode 4 of the paper's bridge at 57.6 Hz, mode 5 at 90 Hz,
    ...) would fold into the phone's band.
    """
    from scipy.signal import firwin, kaiserord, oaconvolve

    if fine.shape[0] == 0:
        return np.zeros((0, fine[:, ::substeps].shape[1]))
    nyq_fine = 0.5 * substeps  # in units of the output rate
    numtaps, kbeta = kaiserord(60.0, 0.1 / nyq_fine)
    numtaps |= 1  # odd: integer group delay
    taps = firwin(numtaps, 0.45 / nyq_fine, window=("kaiser", kbeta))
    out = oaconvolve(fine, taps[None, :], mode="same", axes=1)
    return np.ascontiguousarray(out[:, ::substeps])


def _check_steps(dt: float, substeps: int, n_out: int, beta: float, gamma: float) -> None:
    """The step, sub-steps, sample count and Newmark parameters of :func:`integrate`."""
    if not (isinstance(dt, Real) and math.isfinite(dt) and dt > 0):
        raise InputError(f"the integration step dt must be a positive number of seconds, got {dt!r}")
    for name, v, lo in (("substeps", substeps, 1), ("n_out", n_out, 2)):
        if isinstance(v, bool) or not isinstance(v, Integral) or v < lo:
            raise InputError(f"{name} must be an integer >= {lo}, got {v!r}")
    if not (isinstance(gamma, Real) and 0.5 <= gamma <= 1.0):
        raise InputError(f"Newmark gamma must be between 0.5 and 1, got {gamma!r}")
    if not (isinstance(beta, Real) and 0.0 < beta <= 0.5):
        raise InputError(f"Newmark beta must be in (0, 0.5], got {beta!r}")


def _agent_arrays(
    bridge: Footbridge, agents: list[Agent], n_steps: int
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Position, velocity, on-span flag and force of every agent at every step, checked: one
    sample per step, finite numbers, and on the span wherever the agent touches it."""
    npd = len(agents)
    out = []
    for name, dtype in (("position_m", float), ("velocity_mps", float), ("on_span", np.bool_),
                        ("force_N", float)):
        rows = [np.asarray(getattr(a, name), dtype=dtype) for a in agents]
        for i, r in enumerate(rows):
            if r.shape != (n_steps + 1,):
                raise InputError(f"agent {i}: {name} has shape {r.shape}, expected "
                                 f"({n_steps + 1},): one value per integration step")
            if dtype is float and not np.all(np.isfinite(r)):
                raise InputError(f"agent {i}: {name} holds NaN or inf")
        out.append(np.ascontiguousarray(np.array(rows, dtype=dtype).reshape(npd, n_steps + 1)))
    px, pv, pon, pf = out
    off = pon & ((px < 0.0) | (px > bridge.length_m))
    if off.any():
        i, k = (int(v[0]) for v in np.nonzero(off))
        raise InputError(f"agent {i} touches the bridge at x = {px[i, k]:g} m (step {k}), off the "
                         f"span [0, {bridge.length_m:g}] m")
    return px, pv, pon, pf


def _first_non_finite_sample(by_sample: list[np.ndarray], by_row: list[np.ndarray]) -> int:
    """The first output sample at which any array holds NaN or inf, or -1: ``by_sample``
    arrays are (n, modes), ``by_row`` arrays (rows, n)."""
    firsts = [int(np.argmax(~np.isfinite(a).all(axis=1))) for a in by_sample
              if a.size and not np.isfinite(a).all()]
    firsts += [int(np.argmax(~np.isfinite(a).all(axis=0))) for a in by_row
               if a.size and not np.isfinite(a).all()]
    return min(firsts, default=-1)


def iteration_factor(
    bridge: Footbridge, agents: list[Agent], x_m: np.ndarray, v_mps: np.ndarray,
    on: np.ndarray, dt: float, beta: float = 0.25, gamma: float = 0.5,
) -> float:
    """How much one pass of the iterative scheme multiplies an error in the contact forces, for
    bodies at ``x_m`` moving at ``v_mps`` (those ``on`` the span): the spectral radius of the
    scheme's (linear) iteration matrix at one step. Below 1 the contact force converges, at 1
    or more it diverges whatever ``max_iterations`` or the tolerance.

    A bridge step with forces F moves the contact points by phi_q^T K_d^-1 phi_i F_i (K_d the
    diagonal Newmark stiffness a0 + a1 c_n + omega_n^2 of the modes); the body answers with
    dF_i = -(a0 m_i / d_i) [(k_i + a1 c_i) phi_i + c_i v_i phi_i']^T dq, d_i = a0 m_i + a1 c_i + k_i.
    """
    a0, a1 = 1.0 / (beta * dt * dt), gamma / (beta * dt)
    w2 = bridge.modes.omega_rad_s ** 2
    r0, b0 = bridge.rayleigh_coefficients
    kd = a0 + a1 * (r0 + b0 * w2) + w2
    rows, cols = [], []
    for i, a in enumerate(agents):
        if a.model is None or not on[i]:
            continue
        m, c, k = a.model.mass_kg, a.model.damping_Nspm, a.model.stiffness_Npm
        phi, dphi = bridge.modal_shape(float(x_m[i]))
        d = a0 * m + a1 * c + k
        rows.append((a0 * m / d) * ((k + a1 * c) * phi + c * float(v_mps[i]) * dphi))
        cols.append(phi)
    if not rows:
        return 0.0
    r = (np.array(rows) / kd) @ np.array(cols).T
    return float(np.max(np.abs(np.linalg.eigvals(r))))


def _iteration_failure(bridge, agents, x, v, on, dt, beta, gamma, step, max_iterations,
                       non_finite: bool) -> str:
    """The one-line message for an iterative run that did not converge, or whose contact force
    ran off to inf or NaN (where the kernel's convergence test cannot tell)."""
    rho = iteration_factor(bridge, agents, x, v, on, dt, beta, gamma)
    when = f"t = {step * dt:.4f} s"
    if rho >= 1.0 or non_finite:
        heavy = max((a for a, o in zip(agents, on, strict=True) if a.model is not None and o),
                    key=lambda a: a.model.mass_kg, default=None)
        who = (f" (a {heavy.model.mass_kg:.4g} kg body model on "
               f"{bridge.mass_per_length_kgm * bridge.length_m:.4g} kg of bridge)" if heavy else "")
        return (f"the iterative solver diverges at {when}: each iteration multiplies the change "
                f"of contact force by {rho:.3g} (it converges only below 1){who}, so no "
                "max_iterations or tolerance helps; use simulation.solver = \"coupled\" "
                "(exact, no iteration)")
    return (f"iterative solver did not converge within {max_iterations} iterations at {when} "
            f"(each iteration shrinks the change of contact force only to {rho:.3g} of the last); "
            "raise simulation.max_iterations or loosen tolerance_N")


def integrate(
    bridge: Footbridge,
    agents: list[Agent],
    *,
    dt: float,
    substeps: int,
    n_out: int,
    ambient_N: np.ndarray | None = None,
    solver: str = "coupled",
    stations_m: np.ndarray | None = None,
    beta: float = 0.25,
    gamma: float = 0.5,
    tolerance_N: float = 1e-2,
    relative_tolerance: float = 0.0,
    max_iterations: int = 100,
    initial_modal_displacement: np.ndarray | None = None,
    initial_modal_velocity: np.ndarray | None = None,
    anti_alias: bool = False,
) -> IntegrationResult:
    """Integrate bridge + agents over ``(n_out - 1) * substeps`` steps of ``dt``.

    ``ambient_N`` (n_out, elements - 1): forces on the interior vertical DOFs,
    each row held over one output interval. This is the library-level entry
    used by :func:`simulate` and by verification against published solutions.

    ``anti_alias`` low-passes the pedestrian and station accelerations (see
    :func:`anti_alias_sample`) before sampling them at the output rate, as a
    phone's accelerometer does; otherwise they are point-sampled.
    """
    if solver not in ("coupled", "iterative"):
        raise InputError(f"solver must be 'coupled' or 'iterative', got {solver!r}")
    _check_steps(dt, substeps, n_out, beta, gamma)
    n_steps = (n_out - 1) * substeps
    modes = bridge.modes
    nm = modes.omega_rad_s.size
    omega2 = modes.omega_rad_s**2
    a0, b0 = bridge.rayleigh_coefficients
    cdiag = a0 + b0 * omega2
    phi_full = np.ascontiguousarray(modes.phi_full)
    vert = np.arange(2, 2 * bridge.elements, 2)
    if ambient_N is None:
        amb_modal = np.zeros((n_out, nm))
    else:
        if ambient_N.shape != (n_out, vert.size):
            raise InputError(f"ambient forces must have shape {(n_out, vert.size)}")
        if not np.all(np.isfinite(ambient_N)):
            raise InputError("ambient_N contains NaN or infinite values; the ambient forces "
                             "must be finite numbers of newtons")
        amb_modal = np.ascontiguousarray(ambient_N @ phi_full[vert, :])

    npd = len(agents)
    ped_m = np.array([a.model.mass_kg if a.model else 1.0 for a in agents], dtype=float)
    ped_c = np.array([a.model.damping_Nspm if a.model else 0.0 for a in agents], dtype=float)
    ped_k = np.array([a.model.stiffness_Npm if a.model else 0.0 for a in agents], dtype=float)

    px, pv, pon, pf = _agent_arrays(bridge, agents, n_steps)
    # the bound on the highest mode costs a scan of the span: only for a conditionally
    # stable rule (the default, average acceleration, is stable at any step)
    unstable = None if 2.0 * beta >= gamma else newmark_instability(
        dt, beta, gamma, highest_omega_rad_s(bridge, [a.model for a in agents]))
    if unstable:
        raise InputError(f"{unstable}: shorten the step, or use beta >= gamma / 2 "
                         f"({gamma / 2:.4g}), which is stable at any step")
    stations = np.zeros(0) if stations_m is None else np.asarray(stations_m, float)
    station_phi = np.array([bridge.modal_shape(s)[0] for s in stations]).reshape(stations.size, nm)

    eta = np.zeros(nm) if initial_modal_displacement is None else np.array(initial_modal_displacement, float)
    etad = np.zeros(nm) if initial_modal_velocity is None else np.array(initial_modal_velocity, float)
    if eta.shape != (nm,) or etad.shape != (nm,):
        raise InputError(f"initial modal state must have {nm} entries")
    if not (np.all(np.isfinite(eta)) and np.all(np.isfinite(etad))):
        raise InputError("initial modal state must be finite numbers; it holds NaN or inf")
    z = np.zeros(npd)
    zd = np.zeros(npd)

    out_eta = np.zeros((n_out, nm))
    out_etad = np.zeros((n_out, nm))
    out_etadd = np.zeros((n_out, nm))
    out_z = np.zeros((npd, n_out))
    out_zd = np.zeros((npd, n_out))
    out_zdd = np.zeros((npd, n_out))
    out_fc = np.zeros((npd, n_out))
    iters = np.zeros(n_steps, dtype=np.int64)
    n_fine = n_steps + 1 if anti_alias and substeps > 1 else 0
    fine_zdd = np.zeros((npd, n_fine))
    fine_sacc = np.zeros((stations.size, n_fine))

    tic = time.perf_counter()
    failed = run_kernel(
        solver == "coupled",
        omega2, cdiag, phi_full, bridge.element_length_m, bridge.elements,
        dt, beta, gamma, n_steps, substeps, amb_modal,
        ped_m, ped_c, ped_k, px, pv, pon, pf, station_phi,
        eta, etad, z, zd,
        tolerance_N, relative_tolerance, max_iterations,
        out_eta, out_etad, out_etadd, out_z, out_zd, out_zdd, out_fc, iters,
        fine_zdd, fine_sacc,
    )  # fmt: skip
    wall = time.perf_counter() - tic
    station_acc = station_phi @ out_etadd.T
    if n_fine:
        out_zdd = anti_alias_sample(fine_zdd, substeps)
        station_acc = anti_alias_sample(fine_sacc, substeps)
    bad = _first_non_finite_sample([out_eta, out_etad], [out_z, out_zd, out_zdd, station_acc])
    if failed >= 0 or bad >= 0:
        step = failed if failed >= 0 else max(bad * substeps, 1)
        if solver == "iterative":
            raise InputError(_iteration_failure(bridge, agents, px[:, step], pv[:, step],
                                                pon[:, step], dt, beta, gamma, step,
                                                max_iterations, non_finite=failed < 0))
        raise InputError(f"the integration became non-finite (NaN or inf) at t = {step * dt:.4f} s; "
                         "check the forces and initial state given to integrate()")
    info: dict[str, Any] = {
        "solver": solver,
        "time_step_s": dt,
        "substeps_per_sample": substeps,
        "steps": n_steps,
        "newmark_beta": beta,
        "newmark_gamma": gamma,
        "kernel_wall_time_s": wall,
        "anti_alias": bool(n_fine),
    }
    if solver == "iterative":
        info.update(
            iterations_mean=float(iters.mean()) if n_steps else 0.0,
            iterations_max=int(iters.max()) if n_steps else 0,
            tolerance_N=tolerance_N,
            relative_tolerance=relative_tolerance,
        )
    return IntegrationResult(
        modal_displacement=out_eta,
        modal_velocity=out_etad,
        pedestrian_displacement_m=out_z,
        pedestrian_velocity_mps=out_zd,
        pedestrian_acceleration=out_zdd,
        contact_force_N=out_fc,
        station_displacement_m=station_phi @ out_eta.T,
        station_acceleration_mps2=station_acc,
        info=info,
    )


def simulate(
    scenario: Scenario,
    *,
    initial_modal_displacement: np.ndarray | None = None,
    initial_modal_velocity: np.ndarray | None = None,
) -> Simulation:
    """Simulate ``scenario`` and return every output (see :class:`Simulation`).

    ``initial_modal_*`` (downward positive, mass-normalised modal coordinates)
    start the bridge from a given state instead of rest (used for free-vibration checks).
    """
    bridge: Footbridge = scenario.bridge.build()
    cfg = scenario.simulation
    fs = cfg.sample_rate_hz
    duration = scenario.resolved_duration_s()
    n_out = int(round(duration * fs))
    if n_out < 2:
        raise InputError(f"simulation.duration_s = {duration} s gives fewer than 2 samples at {fs} Hz")
    dt, sub = scenario.resolved_time_step_s()
    n_steps = (n_out - 1) * sub
    t_out = np.arange(n_out) / fs
    t_steps = np.arange(n_steps + 1) * dt

    rng = np.random.default_rng(scenario.ambient.seed)
    amb = ambient_forces(n_out, bridge.elements - 1, scenario.ambient.force_std_N, rng)
    if not np.all(np.isfinite(amb)):
        raise InputError(f"ambient.force_std_N = {scenario.ambient.force_std_N:g} N is too large: "
                         "the ambient force array contains NaN or infinite values")
    peds = scenario.pedestrians
    models = tuple(_pedestrian_model(p) for p in peds)
    npd = len(peds)
    px, pv, pon, pf = _trajectories(scenario, t_steps)
    stations = np.asarray(cfg.stations_m, dtype=float)
    res = integrate(
        bridge,
        [Agent(m, px[i], pv[i], pon[i], pf[i]) for i, m in enumerate(models)],
        dt=dt,
        substeps=sub,
        n_out=n_out,
        ambient_N=amb,
        solver=cfg.solver,
        stations_m=stations,
        beta=cfg.newmark_beta,
        gamma=cfg.newmark_gamma,
        tolerance_N=cfg.tolerance_N,
        relative_tolerance=cfg.relative_tolerance,
        max_iterations=cfg.max_iterations,
        initial_modal_displacement=initial_modal_displacement,
        initial_modal_velocity=initial_modal_velocity,
        anti_alias=cfg.anti_alias,
    )
    acc_clean = 0.0 - res.pedestrian_acceleration  # upward positive, no negative zeros
    noise_rng = np.random.default_rng(scenario.noise.seed)
    acc = np.array([add_measurement_noise(a, scenario.noise.level, noise_rng) for a in acc_clean])
    acc = acc.reshape(npd, n_out)
    pos = np.where(pon[:, ::sub], px[:, ::sub], np.nan)

    truth = _truth(scenario, bridge, models)
    return Simulation(
        scenario=scenario,
        time_s=t_out,
        pedestrian_acceleration_mps2=acc,
        pedestrian_acceleration_clean_mps2=acc_clean,
        pedestrian_position_m=pos,
        contact_force_N=res.contact_force_N,
        stations_m=stations,
        bridge_displacement_m=-res.station_displacement_m,
        bridge_acceleration_mps2=-res.station_acceleration_mps2,
        modal_displacement=res.modal_displacement,
        modal_velocity=res.modal_velocity,
        pedestrian_displacement_m=res.pedestrian_displacement_m,
        pedestrian_velocity_mps=res.pedestrian_velocity_mps,
        pedestrian_models=models,
        truth=truth,
        solver_info=res.info,
    )


def _truth(scenario: Scenario, bridge: Footbridge, models) -> dict[str, Any]:
    fixed = [
        (m, p.position_m)
        for m, p in zip(models, scenario.pedestrians, strict=True)
        if not isinstance(p, WalkingConfig)
    ]
    truth: dict[str, Any] = {
        "bridge_frequencies_hz": [float(f) for f in bridge.frequencies_hz[:N_TRUTH_MODES]],
        "analytic_frequencies_hz": [float(f) for f in bridge.analytic_frequencies_hz(N_TRUTH_MODES)],
        "modal_damping_ratios": [float(x) for x in bridge.modal_damping_ratios[:N_TRUTH_MODES]],
        "coupled_frequencies_hz": None,
        "coupled_undamped_frequencies_hz": None,
    }
    if fixed:
        cm = coupled_modes(bridge, fixed, n_modes=3)
        truth["coupled_frequencies_hz"] = [float(f) for f in cm.frequencies_hz]
        truth["coupled_undamped_frequencies_hz"] = [float(f) for f in cm.undamped_frequencies_hz]
        truth["coupled_damping_ratios"] = [float(x) for x in cm.damping_ratios]
    peds = []
    for m, p in zip(models, scenario.pedestrians, strict=True):
        d: dict[str, Any] = {
            "activity": p.activity,
            "pedestrian_mass_kg": p.mass_kg,
            "model_mass_kg": m.mass_kg,
            "model_damping_Nspm": m.damping_Nspm,
            "model_stiffness_Npm": m.stiffness_Npm,
            "model_frequency_hz": m.frequency_hz,
        }
        if p.label:
            d["label"] = p.label
        if isinstance(p, WalkingConfig):
            d.update(pacing_hz=p.resolved_pacing_hz, speed_mps=p.resolved_speed_mps,
                     start_time_s=p.start_time_s, direction=p.direction)
        else:
            d["position_m"] = p.position_m
        peds.append(d)
    truth["pedestrians"] = peds
    return truth
