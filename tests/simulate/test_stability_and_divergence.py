"""Where the time stepping can blow up: a conditionally stable Newmark rule, and the paper's
iterative scheme for a body heavy against the bridge. Both used to return NaN (or inf) as if
it were a result."""

from __future__ import annotations

import math

import numpy as np
import pytest

from pedsense.errors import InputError
from pedsense.model import Footbridge, standing_sdof
from pedsense.simulate import Scenario, simulate
from pedsense.simulate.solver import Agent, integrate, iteration_factor


# ------------------------------------------------------------------ Newmark stability
def _free_top_mode(bridge: Footbridge, dt: float, beta: float, gamma: float, steps: int):
    nm = bridge.modes.omega_rad_s.size
    eta0 = np.zeros(nm)
    eta0[-1] = 1e-6  # the highest FE mode, the one that goes unstable first
    return integrate(bridge, [], dt=dt, substeps=1, n_out=steps, beta=beta, gamma=gamma,
                     initial_modal_displacement=eta0)


def test_linear_acceleration_is_refused_beyond_its_textbook_step_limit():
    """beta = 1/6, gamma = 1/2 (linear acceleration) is stable for dt < (sqrt(3)/pi) T_min =
    0.551 T_min (Hughes, Table 9.1.1: Omega_crit = 2 sqrt(3)); the paper's bridge's highest FE
    mode is at 1827 Hz, so 0.302 ms. The 0.5 ms default gave NaN before."""
    bridge = Footbridge()
    t_min = 1.0 / bridge.frequencies_hz[-1]
    limit = math.sqrt(3) / math.pi * t_min
    assert limit == pytest.approx(3.02e-4, rel=2e-3)
    # just inside: the free top mode keeps its amplitude (no numerical damping at gamma = 1/2)
    res = _free_top_mode(bridge, 0.99 * limit, 1 / 6, 0.5, 4001)
    y = res.modal_displacement[:, -1]
    assert np.all(np.isfinite(y)) and np.abs(y).max() < 1.5e-6
    # just outside: refused, naming the limit, instead of growing to inf
    with pytest.raises(InputError) as exc:
        _free_top_mode(bridge, 1.01 * limit, 1 / 6, 0.5, 11)
    msg = str(exc.value)
    assert "stable only for time steps below 0.000302 s" in msg and "1827 Hz" in msg
    assert "\n" not in msg


def test_the_refusal_is_where_the_recurrence_really_goes_unstable():
    """The same limit from the Newmark recurrence itself (pure numpy, one undamped SDOF): the
    amplification matrix's spectral radius crosses 1 at Omega = 1/sqrt(gamma/2 - beta)."""
    def spectral_radius(omega_dt, beta, gamma):
        # u'' + w^2 u = 0 with Newmark: [u, v dt, a dt^2]_{n+1} = A [u, v dt, a dt^2]_n
        w2 = omega_dt**2
        d = 1 + beta * w2
        cols = []  # one step from each unit state
        for e in np.eye(3):
            u, v, acc = e
            u1 = (u + v + (0.5 - beta) * acc) / d
            acc1 = -w2 * u1
            v1 = v + (1 - gamma) * acc + gamma * acc1
            cols.append([u1, v1, acc1])
        a = np.array(cols).T
        return max(abs(np.linalg.eigvals(a)))

    for beta, gamma in ((1 / 6, 0.5), (0.25, 0.6), (0.1, 0.5)):
        crit = 1 / math.sqrt(gamma / 2 - beta)
        assert spectral_radius(0.999 * crit, beta, gamma) <= 1 + 1e-9
        assert spectral_radius(1.001 * crit, beta, gamma) > 1 + 1e-3
        bridge = Footbridge()
        w_top = 2 * math.pi * bridge.frequencies_hz[-1]
        _free_top_mode(bridge, 0.995 * crit / w_top, beta, gamma, 3)  # accepted
        with pytest.raises(InputError, match="stable only for time steps below"):
            _free_top_mode(bridge, 1.005 * crit / w_top, beta, gamma, 3)
    # average acceleration (and any 2 beta >= gamma) is stable at any step
    _free_top_mode(Footbridge(), 0.05, 0.25, 0.5, 3)
    _free_top_mode(Footbridge(), 0.05, 0.3, 0.6, 3)


def test_a_scenario_with_linear_acceleration_gets_a_stable_default_step():
    """newmark_beta = 1/6 without time_step_s: the default step was 0.5 ms and every sample NaN."""
    sc = Scenario.from_dict({"simulation": {"duration_s": 2.0, "newmark_beta": 1 / 6},
                             "pedestrians": [{"activity": "standing"}]})
    dt, sub = sc.resolved_time_step_s()
    assert dt < 3.02e-4 and sub * dt == pytest.approx(0.01)
    a = simulate(sc).pedestrian_acceleration_mps2[0]
    assert np.all(np.isfinite(a)) and 0 < np.abs(a).max() < 0.1
    # and the same record as average acceleration, to integration accuracy
    ref = simulate(Scenario.from_dict({"simulation": {"duration_s": 2.0, "time_step_s": dt},
                                       "pedestrians": [{"activity": "standing"}]}))
    b = ref.pedestrian_acceleration_mps2[0]
    assert np.sqrt(np.mean((a - b) ** 2)) < 0.02 * np.sqrt(np.mean(b**2))


@pytest.mark.parametrize("sim, named", [
    ({"newmark_beta": 1 / 6, "time_step_s": 5e-4}, "simulation.time_step_s: Newmark beta = 0.1667"),
    ({"newmark_gamma": 0.6, "time_step_s": 5e-4}, "below 0.00039 s"),
])
def test_a_scenario_step_too_long_for_its_newmark_rule_is_one_line(sim, named):
    with pytest.raises(InputError) as exc:
        Scenario.from_dict({"simulation": {"duration_s": 2.0, **sim},
                            "pedestrians": [{"activity": "standing"}]})
    assert named in str(exc.value) and "\n" not in str(exc.value)


# ------------------------------------------------------------------ iterative divergence
def _plank(mass_per_length=10.0, span=5.0, damping=0.01):
    """A light span with its first mode at the standing body's 5.74 Hz."""
    ei = (5.74 * 2 * span**2 / np.pi) ** 2 * mass_per_length
    return Footbridge(span, ei, mass_per_length, 10, damping)


def _standing_run(bridge, mass_kg, dt, n_out=201, **kw):
    agent = Agent(standing_sdof(mass_kg), np.full(n_out, 2.0), np.zeros(n_out),
                  np.ones(n_out, bool), np.zeros(n_out))
    amb = np.random.default_rng(0).standard_normal((n_out, bridge.elements - 1))
    return agent, integrate(bridge, [agent], dt=dt, substeps=1, n_out=n_out, ambient_N=amb, **kw)


def test_iteration_factor_predicts_the_iteration_count_and_the_breakdown():
    """The scheme is linear in the contact force: each pass multiplies its error by rho, so it
    needs ~log(tol / dF0) / log(rho) passes, and never converges at rho >= 1."""
    bridge, dt = _plank(), 2e-3
    rho = {}
    for m in (40.0, 100.0, 150.0, 170.0, 200.0):
        agent = Agent(standing_sdof(m), np.full(2, 2.0), np.zeros(2), np.ones(2, bool), np.zeros(2))
        rho[m] = iteration_factor(bridge, [agent], np.array([2.0]), np.array([0.0]),
                                  np.array([True]), dt)
    assert rho[170.0] < 1.0 < rho[200.0]
    # passes x log(1/rho) is the same (log(dF0 / tol)) whatever the body: measured 21.6-22.4
    logs = []
    for m in (40.0, 100.0, 150.0):
        _, res = _standing_run(bridge, m, dt, solver="iterative", tolerance_N=1e-9,
                               max_iterations=5000)
        logs.append(res.info["iterations_mean"] * math.log(1 / rho[m]))
    assert max(logs) / min(logs) < 1.15
    # below 1 it converges (slowly) to the coupled answer ...
    _, it = _standing_run(bridge, 170.0, dt, solver="iterative", tolerance_N=1e-9,
                          max_iterations=5000)
    _, co = _standing_run(bridge, 170.0, dt, solver="coupled")
    scale = np.abs(co.pedestrian_acceleration).max()
    assert np.abs(it.pedestrian_acceleration - co.pedestrian_acceleration).max() < 1e-8 * scale
    # ... above it no iteration count helps, and the error says so and what to use instead
    with pytest.raises(InputError) as exc:
        _standing_run(bridge, 200.0, dt, solver="iterative", max_iterations=5000)
    msg = str(exc.value)
    assert "diverges at t = 0.0020 s" in msg and 'solver = "coupled"' in msg and "\n" not in msg


def test_a_diverging_iteration_is_an_error_not_a_nan_record():
    """A 250 kg person on a 50 kg plank at a 10 ms step: with max_iterations = 10000 the contact
    force ran off to inf, NaN passed the convergence test, and simulate returned NaN samples."""
    span, mb = 5.0, 10.0
    sc = Scenario.from_dict({
        "bridge": {"length_m": span, "mass_per_length_kgm": mb, "damping_ratio": 0.01,
                   "flexural_rigidity_Nm2": (5.74 * 2 * span**2 / np.pi) ** 2 * mb},
        "simulation": {"duration_s": 5.0, "time_step_s": 0.01, "solver": "iterative",
                       "max_iterations": 10000},
        "pedestrians": [{"activity": "standing", "mass_kg": 250.0, "position_m": 2.0}]})
    with pytest.raises(InputError, match=r"iterative solver diverges .* by 3\.?\d* \(it converges "
                                         r"only below 1\) \(a 257\.5 kg body model on 50 kg of bridge\)"):
        simulate(sc)
    # the coupled solver has no such limit
    d = sc.to_dict()
    d["simulation"]["solver"] = "coupled"
    a = simulate(Scenario.from_dict(d)).pedestrian_acceleration_mps2[0]
    assert np.all(np.isfinite(a)) and np.abs(a).max() > 0
