"""The public crowd metric: random bridges, random crowds, blind consensus, success rates.

One *trial* draws a footbridge (f_b1 1.5-8 Hz, span 15-50 m, mass 150-600 kg/m,
damping 0-2 %, the ranges of :mod:`pedsense.signal.validate`) and ``N``
independent crossings of it, each simulated on its own with its own ambient
excitation and measurement noise:

* 60 % walkers: pacing rate 1.6-2.5 Hz drawn per person, speed 0.75 m per step
  x pacing rate x U(0.85, 1.15) (0.8-3.5 m/s);
* 20 % standing and 20 % jumping (1-3 jumps) at a position away from the
  supports and midspan (15-42 % of the span from either end), 15-40 s records;
* body mass 45-100 kg, measurement noise 0-10 % (paper Eq. 10).

Each record is identified **blind** (``use_metadata=False``: no activity, mass,
speed or span given), its peaks go into :func:`pedsense.crowd.consensus`, and
the consensus is compared with the *empty-bridge* FE frequencies:

* the consensus's f_b1 is its **lowest** mode, the one a blind reader takes for
  f_b1 (no bridge mode lies below it); the trial is hit when it lies within
  ``tolerance_pct`` (0.5 %) of the FE f_b1, and f_b1 is *found* when it lies
  within 3 %. ``f1_nearest_success`` keeps the looser reading used until
  2026-12-15: the consensus mode *nearest* f_b1 within 0.5 %, which also counts a
  trial whose lowest mode is a spurious neighbour below f_b1;
* f_b2 is counted where it lies below 80 % of Nyquist and hit when the consensus
  mode nearest it (within 3 %) lies within 0.5 % (which consensus mode is f_b2 is
  not decided blind). The error quantiles are those of the lowest mode, however far
  off it lies (None where a quantile falls on a trial without any mode).

With ``hinted=True`` every record's modes are first moved to its empty-bridge
estimate, and the consensus then uses every record symmetrically (the trimmed mean, no
walker preference: there is no added mass left to work around).

The trial seeds are ``[seed, trial]`` so results do not depend on scheduling.
"""

from __future__ import annotations

from collections.abc import Callable
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass
from typing import Any

import numpy as np

from pedsense.crowd.aggregate import crowd_identify_options
from pedsense.errors import InputError
from pedsense.signal.added_mass import uniform_modal_mass_kg
from pedsense.signal.validate import DAMPING_RANGE, draw_bridge_geometry, scenario_hints

#: A consensus mode within this relative distance of f_b1 (f_b2) counts as found.
FOUND_WINDOW_REL = 0.03

#: Share of walkers / standing / jumping pedestrians in a random crowd.
ACTIVITY_SHARES: tuple[tuple[str, float], ...] = (
    ("walking", 0.6), ("standing", 0.2), ("jumping", 0.2),
)


def draw_bridge(rng: np.random.Generator) -> dict[str, Any]:
    """A random footbridge (scenario ``bridge`` table) from the ranges of the single-record
    validation (:func:`pedsense.signal.validate.draw_bridge_geometry`, f_b1 in 1.5-8 Hz), its
    damping ratio drawn right after."""
    return {**draw_bridge_geometry(rng), "damping_ratio": float(rng.uniform(*DAMPING_RANGE))}


def draw_pedestrian(rng: np.random.Generator, span_m: float) -> tuple[dict[str, Any], float | None]:
    """A random pedestrian (scenario entry) and the record length (None: until they leave)."""
    u = rng.random()
    acts = [a for a, _ in ACTIVITY_SHARES]
    cum = np.cumsum([s for _, s in ACTIVITY_SHARES])
    activity = acts[int(np.searchsorted(cum, u * cum[-1], side="right").clip(0, len(acts) - 1))]
    ped: dict[str, Any] = {"activity": activity, "mass_kg": float(rng.uniform(45.0, 100.0))}
    if activity == "walking":
        fp = float(rng.uniform(1.6, 2.5))
        ped["pacing_hz"] = fp
        ped["speed_mps"] = float(np.clip(0.75 * fp * rng.uniform(0.85, 1.15), 0.8, 3.5))
        return ped, None
    s = float(rng.uniform(0.15, 0.42))
    ped["position_m"] = span_m * (s if rng.random() < 0.5 else 1.0 - s)
    if activity == "jumping":
        ped["jumps"] = int(rng.integers(1, 4))
    return ped, float(rng.uniform(15.0, 40.0))


def crowd_scenarios(
    bridge: dict[str, Any], n: int, rng: np.random.Generator
) -> list[dict[str, Any]]:
    """``n`` single-pedestrian scenarios (one crossing each) on ``bridge``."""
    out = []
    for _ in range(n):
        ped, duration = draw_pedestrian(rng, bridge["length_m"])
        sim: dict[str, Any] = {"sample_rate_hz": 100.0, "solver": "coupled"}
        if duration is not None:
            sim["duration_s"] = duration
        out.append({
            "bridge": dict(bridge),
            "ambient": {"force_std_N": 1.0, "seed": int(rng.integers(0, 2**31 - 1))},
            "noise": {"level": float(rng.uniform(0.0, 0.10)),
                      "seed": int(rng.integers(0, 2**31 - 1))},
            "simulation": sim,
            "pedestrians": [ped],
        })
    return out


def draw_trial(seed: int, trial: int, crossings: int) -> tuple[dict[str, Any], list[dict[str, Any]]]:
    """Bridge and crowd scenarios of trial ``trial`` of a run seeded ``seed``."""
    rng = np.random.default_rng([seed, trial])
    bridge = draw_bridge(rng)
    return bridge, crowd_scenarios(bridge, crossings, rng)


def _hinted_identification(rec: Any, scenario: dict[str, Any], opts: dict[str, Any]) -> Any:
    """Identify with what a deployment could know, and move the modes to the empty bridge."""
    from dataclasses import replace

    from pedsense.signal import identify

    hints = scenario_hints(scenario, scenario["pedestrians"][0].get("speed_mps"))
    ident = identify(rec, use_metadata=False, **hints, **opts)
    modes = []
    for m in ident.modes:
        f0 = m.frequency_hz if m.empty_bridge_frequency_hz is None else m.empty_bridge_frequency_hz
        modes.append(replace(m, frequency_hz=f0))
    return replace(ident, modes=tuple(modes))


def identify_scenarios(
    scenarios: list[dict[str, Any]], hinted: bool = False,
    identify_options: dict[str, Any] | None = None,
) -> tuple[list[Any], list[float]]:
    """Simulate and identify each scenario; also return the empty-bridge frequencies.

    ``hinted=False``: blind (no metadata, no hints). ``hinted=True``: activity,
    mass, position or speed, span and the bridge's mass per length are given and
    each mode is moved to the identification's empty-bridge estimate (walkers:
    the crossing mean of the added mass, where the pacing rate was found).
    ``identify_options``: extra keyword arguments of :func:`pedsense.signal.identify`
    (over :data:`pedsense.crowd.aggregate.CROWD_IDENTIFY_OPTIONS`).
    """
    idents, truth, _ = _simulate_and_identify(scenarios, hinted, identify_options)
    return idents, truth


def _simulate_and_identify(
    scenarios: list[dict[str, Any]], hinted: bool, identify_options: dict[str, Any] | None,
) -> tuple[list[Any], list[float], list[float]]:
    """:func:`identify_scenarios` plus each pedestrian's coupled f_b1 (:func:`coupled_f1_hz`).

    ``identify_options`` override :data:`pedsense.crowd.aggregate.CROWD_IDENTIFY_OPTIONS`.
    """
    opts = crowd_identify_options(identify_options)
    from pedsense.signal import identify
    from pedsense.simulate import Scenario, simulate

    idents = []
    truth: list[float] = []
    coupled: list[float] = []
    for d in scenarios:
        sim = simulate(Scenario.from_dict(d))
        rec = sim.recording(0)
        if hinted:
            idents.append(_hinted_identification(rec, d, opts))
        else:
            idents.append(identify(rec, use_metadata=False, **opts))
        truth = [float(f) for f in sim.truth["bridge_frequencies_hz"]]
        coupled.append(coupled_f1_hz(sim))
    return idents, truth, coupled


def coupled_f1_hz(sim: Any) -> float:
    """The f_b1 a single pedestrian's noise-free record holds: the bridge with them on it.

    Standing or jumping: the coupled eigenvalue with the body at its position (the
    simulator's truth). Walking: the coupled f_b1 averaged over the crossing, weighted
    by the mode's energy phi_1(x)^2 (:func:`pedsense.model.coupled_modes.crossing_frequencies_hz`).
    """
    coupled = sim.truth.get("coupled_frequencies_hz")
    if coupled:
        return float(coupled[0])
    from pedsense.model.coupled_modes import crossing_frequencies_hz

    return float(crossing_frequencies_hz(sim.scenario.bridge.build(), sim.pedestrian_models[0], 1)[0])


#: Relative floor of a record's uncertainty in the oracle's weights, as in
#: :func:`pedsense.crowd.consensus` (``uncertainty_floor_rel``): added in quadrature, and
#: standing in for a missing uncertainty.
ORACLE_FLOOR_REL = 0.002


def oracle_f1_error_pct(idents: list[Any], coupled_f1_hz: list[float],
                        window_rel: float = 0.03) -> float | None:
    """Error (%) of a consensus that knew every pedestrian's added mass and their f_b1 peak.

    Of each record's modes within ``window_rel`` of the frequency its noise-free
    record holds (``coupled_f1_hz``: the coupled f_b1), the nearest is taken and its
    own error against that coupled value kept (the mass shift removed exactly); the
    errors are averaged with weights 1 / (u_rel^2 + 0.2 %^2). No real consensus has
    that knowledge: its success rate is a reference for what correcting the added
    mass (hinted, or a better blind model) could reach with these per-record
    estimates, not a strict bound (a plain mean: a robust one can do better where a
    record took a wrong peak inside the window). None when no record has a mode in
    its window.
    """
    errs, wts = [], []
    for ident, fc in zip(idents, coupled_f1_hz, strict=True):
        m = min(ident.modes, key=lambda m: abs(m.frequency_hz / fc - 1.0), default=None)
        if m is None or abs(m.frequency_hz / fc - 1.0) > window_rel:
            continue
        u = m.uncertainty_hz / m.frequency_hz
        if not (np.isfinite(u) and u > 0):
            u = ORACLE_FLOOR_REL
        errs.append(m.frequency_hz / fc - 1.0)
        wts.append(1.0 / (u**2 + ORACLE_FLOOR_REL**2))
    if not errs:
        return None
    return 100.0 * float(np.average(errs, weights=wts))


@dataclass(frozen=True)
class TrialResult:
    """Outcome of one crowd trial."""

    trial: int
    f1_hz: float
    f2_hz: float
    consensus_hz: tuple[float, ...]
    f1_estimate_hz: float | None
    f2_estimate_hz: float | None
    f1_support: int
    f2_considered: bool
    tolerance_pct: float
    activities: dict[str, int]
    #: each pedestrian's coupled f_b1 (:func:`coupled_f1_hz`), in crowd order
    coupled_f1_hz: tuple[float, ...] = ()
    #: :func:`oracle_f1_error_pct` of the blind records (None: hinted, or no f_b1 mode)
    oracle_f1_error_pct: float | None = None
    #: the consensus mode nearest f_b1 within 3 % (``f1_estimate_hz`` is the lowest mode)
    f1_nearest_hz: float | None = None

    @property
    def f1_error_pct(self) -> float | None:
        if self.f1_estimate_hz is None:
            return None
        return 100.0 * (self.f1_estimate_hz / self.f1_hz - 1.0)

    @property
    def f2_error_pct(self) -> float | None:
        if self.f2_estimate_hz is None:
            return None
        return 100.0 * (self.f2_estimate_hz / self.f2_hz - 1.0)

    @property
    def f1_reachable(self) -> bool | None:
        """Whether some pedestrian's coupled f_b1 lies within the tolerance of the empty bridge.

        When none does, every noise-free record misses the window, and a consensus
        that stays within the range of its records' frequencies cannot hit it
        (blind: the pedestrians' added mass is what puts them outside). None when
        the coupled frequencies are not known.
        """
        if not self.coupled_f1_hz:
            return None
        return bool(min(abs(100.0 * (fc / self.f1_hz - 1.0)) for fc in self.coupled_f1_hz)
                    <= self.tolerance_pct)

    @property
    def f1_oracle_hit(self) -> bool:
        e = self.oracle_f1_error_pct
        return e is not None and abs(e) <= self.tolerance_pct

    @property
    def f1_hit(self) -> bool:
        e = self.f1_error_pct
        return e is not None and abs(e) <= self.tolerance_pct

    @property
    def f1_found(self) -> bool:
        """The lowest consensus mode lies within 3 % of f_b1."""
        e = self.f1_error_pct
        return e is not None and abs(e) <= 100.0 * FOUND_WINDOW_REL

    @property
    def f1_nearest_hit(self) -> bool:
        """The looser reading: the consensus mode nearest f_b1 lies within the tolerance."""
        return (self.f1_nearest_hz is not None
                and abs(100.0 * (self.f1_nearest_hz / self.f1_hz - 1.0)) <= self.tolerance_pct)

    @property
    def f2_hit(self) -> bool:
        e = self.f2_error_pct
        return self.f2_considered and e is not None and abs(e) <= self.tolerance_pct

    def to_dict(self) -> dict[str, Any]:
        return {
            "trial": self.trial, "f1_hz": self.f1_hz, "f2_hz": self.f2_hz,
            "consensus_hz": list(self.consensus_hz), "f1_estimate_hz": self.f1_estimate_hz,
            "f2_estimate_hz": self.f2_estimate_hz, "f1_error_pct": self.f1_error_pct,
            "f2_error_pct": self.f2_error_pct, "f1_hit": self.f1_hit, "f2_hit": self.f2_hit,
            "f1_support": self.f1_support, "f2_considered": self.f2_considered,
            "activities": dict(self.activities),
            "coupled_f1_shift_pct": [100.0 * (fc / self.f1_hz - 1.0) for fc in self.coupled_f1_hz],
            "f1_reachable": self.f1_reachable,
            "oracle_f1_error_pct": self.oracle_f1_error_pct,
            "f1_nearest_hz": self.f1_nearest_hz, "f1_nearest_hit": self.f1_nearest_hit,
        }


def check_crowd_modes(hinted: bool, known_bridge_mass: bool) -> None:
    """:class:`InputError` when both are asked for: hinted records are already corrected."""
    if hinted and known_bridge_mass:
        raise InputError("hinted and known_bridge_mass exclude each other (hinted records are "
                         "already corrected)")


def run_trial(
    seed: int, trial: int, crossings: int, tolerance_pct: float = 0.5,
    consensus_kwargs: dict[str, Any] | None = None, hinted: bool = False,
    identify_options: dict[str, Any] | None = None, known_bridge_mass: bool = False,
) -> TrialResult:
    """Simulate one crowd, vote its consensus blind and score it (a top-level, picklable job).

    ``known_bridge_mass``: the records are identified blind, but the consensus is told the
    bridge's modal mass m_b L / 2 (``consensus(modal_mass_kg=...)``)."""
    from pedsense.crowd.aggregate import consensus_from_identifications

    check_crowd_modes(hinted, known_bridge_mass)
    bridge, scen = draw_trial(seed, trial, crossings)
    idents, truth, coupled = _simulate_and_identify(scen, hinted, identify_options)
    # hinted modes are already moved to the empty bridge: the one-sided likelihood has no
    # added mass left to correct, so every corrected record, the precise jumps included,
    # counts symmetrically (trimmed mean, no walker preference)
    ckw = {"estimator": "trimmed-mean" if hinted else "one-sided", "prefer_walkers": not hinted,
           **(consensus_kwargs or {})}
    if known_bridge_mass:
        ckw["modal_mass_kg"] = uniform_modal_mass_kg(bridge["mass_per_length_kgm"],
                                                     bridge["length_m"])
    cons = consensus_from_identifications(idents, **ckw)
    f1, f2 = truth[0], truth[1]
    nyq = 50.0
    # f_b1 is the lowest consensus mode (modes are sorted); f_b2 the one nearest it
    m1 = cons.modes[0] if cons.modes else None
    near1 = cons.nearest(f1, rel_tol=FOUND_WINDOW_REL)
    m2 = cons.nearest(f2, rel_tol=FOUND_WINDOW_REL)
    acts: dict[str, int] = {}
    for d in scen:
        a = d["pedestrians"][0]["activity"]
        acts[a] = acts.get(a, 0) + 1
    return TrialResult(
        trial=trial, f1_hz=f1, f2_hz=f2, consensus_hz=cons.frequencies_hz,
        f1_estimate_hz=None if m1 is None else m1.frequency_hz,
        f2_estimate_hz=None if m2 is None else m2.frequency_hz,
        f1_support=0 if m1 is None else m1.support,
        f2_considered=bool(f2 < 0.8 * nyq), tolerance_pct=tolerance_pct, activities=acts,
        coupled_f1_hz=tuple(coupled),
        # hinted modes are already corrected: the oracle is defined on the blind records
        oracle_f1_error_pct=None if hinted else oracle_f1_error_pct(idents, coupled),
        f1_nearest_hz=None if near1 is None else near1.frequency_hz,
    )


def summarize(results: list[TrialResult]) -> dict[str, Any]:
    """Success rates and error percentiles over trials."""
    n = len(results)
    e1 = np.array([abs(r.f1_error_pct) if r.f1_error_pct is not None else np.inf for r in results])
    f2c = [r for r in results if r.f2_considered]
    e2 = np.array([abs(r.f2_error_pct) if r.f2_error_pct is not None else np.inf for r in f2c])

    reach = [r.f1_reachable for r in results if r.f1_reachable is not None]

    def pct(a: np.ndarray, q: float) -> float | None:
        if a.size == 0:
            return None
        v = float(np.percentile(a, q, method="higher"))
        return v if np.isfinite(v) else None

    return {
        "trials": n,
        "f1_success": float(np.mean([r.f1_hit for r in results])) if n else None,
        "f1_found": float(np.mean([r.f1_found for r in results])) if n else None,
        # the looser reading used until 2026-12-15 (nearest consensus mode, not the lowest)
        "f1_nearest_success": float(np.mean([r.f1_nearest_hit for r in results])) if n else None,
        # noise-free reference: some pedestrian's coupled f_b1 within the tolerance
        "f1_reachable": float(np.mean(reach)) if reach else None,
        # the same records combined by a consensus that knew each added mass and f_b1 peak
        "f1_oracle_success": (float(np.mean([r.f1_oracle_hit for r in results]))
                              if n and any(r.oracle_f1_error_pct is not None for r in results)
                              else None),
        "f1_median_abs_error_pct": pct(e1, 50),
        "f1_p95_abs_error_pct": pct(e1, 95),
        "f2_considered": len(f2c),
        "f2_success": float(np.mean([r.f2_hit for r in f2c])) if f2c else None,
        "f2_median_abs_error_pct": pct(e2, 50),
        "f2_p95_abs_error_pct": pct(e2, 95),
    }


def crowd_validation(
    crossings: int,
    trials: int,
    seed: int = 0,
    workers: int | None = None,
    *,
    tolerance_pct: float = 0.5,
    progress: Callable[[TrialResult], None] | None = None,
    consensus_kwargs: dict[str, Any] | None = None,
    hinted: bool = False,
    identify_options: dict[str, Any] | None = None,
    known_bridge_mass: bool = False,
) -> dict[str, Any]:
    """Run ``trials`` random crowds of ``crossings`` pedestrians; blind consensus; success rates.

    ``known_bridge_mass``: blind records, but the consensus knows each bridge's modal mass
    (what a deployment with the bridge's drawings knows, :func:`run_trial`).

    Returns ``{"crossings", "trials", "seed", "tolerance_pct", "summary": {...},
    "results": [per-trial dicts]}``; ``summary`` holds ``f1_success`` (share of
    trials whose consensus f_b1, its lowest mode, is within ``tolerance_pct`` of the
    empty-bridge value), ``f1_nearest_success`` (the same for the mode nearest f_b1),
    ``f2_success`` (over the trials where f_b2 < 80 % of Nyquist) and
    error percentiles. ``workers``: processes (None = all cores, 1 = in-process).
    """
    if crossings < 1:
        raise InputError(f"crossings must be at least 1, got {crossings}")
    if trials < 1:
        raise InputError(f"trials must be at least 1, got {trials}")
    if seed < 0:
        raise InputError(f"seed must be a non-negative integer, got {seed}")
    if workers is not None and workers < 1:
        raise InputError(f"workers must be at least 1, got {workers}")
    results: list[TrialResult] = []
    check_crowd_modes(hinted, known_bridge_mass)
    args = [(seed, t, crossings, tolerance_pct, consensus_kwargs, hinted, identify_options,
             known_bridge_mass) for t in range(trials)]
    if workers == 1 or trials == 1:
        for a in args:
            r = run_trial(*a)
            results.append(r)
            if progress:
                progress(r)
    else:
        with ProcessPoolExecutor(max_workers=workers) as ex:
            futs = [ex.submit(run_trial, *a) for a in args]
            for fut in futs:
                r = fut.result()
                results.append(r)
                if progress:
                    progress(r)
    results.sort(key=lambda r: r.trial)
    return {
        "crossings": crossings, "trials": trials, "seed": seed, "tolerance_pct": tolerance_pct,
        "hinted": hinted, "known_bridge_mass": known_bridge_mass, "identify_options": crowd_identify_options(identify_options), "summary": summarize(results), "results": [r.to_dict() for r in results],
    }
