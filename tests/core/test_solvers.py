"""Solvers against published solutions (GUIDE §4), closed forms and each other."""

import re

import numpy as np
import pytest

from pedsense.model import BiodynamicSDOF, Footbridge
from pedsense.simulate import Scenario, simulate
from pedsense.simulate.solver import Agent, integrate


def moving_load(bridge, model, force_N, speed, dt, solver="coupled", extra_s=0.0):
    """One body crossing ``bridge`` at ``speed``; midspan deflection (upward positive)."""
    span = bridge.length_m
    n_out = int(round((span / speed + extra_s) / dt)) + 1
    t = np.arange(n_out) * dt
    x = speed * t
    on = x <= span
    agent = Agent(model, np.clip(x, 0, span), np.where(on, speed, 0.0), on, np.where(on, force_N, 0.0))
    res = integrate(bridge, [agent], dt=dt, substeps=1, n_out=n_out, solver=solver,
                    stations_m=[span / 2])
    return t, -res.station_displacement_m[0], res


@pytest.mark.parametrize("solver", ["coupled", "iterative"])
def test_sprung_mass_matches_vbi2d_verification(solver):
    # DanielCanteroNTNU/VBI-2D set: peak midspan deflection -0.41855 mm at t = 0.436 s
    bridge = Footbridge(25.0, 3.5e10 * 1.3901, 18358.0, 10, 0.0)
    t, w, _ = moving_load(bridge, BiodynamicSDOF(5750.0, 0.0, 1595e3), 5750 * 9.81, 25.0, 1e-3,
                          solver)
    i = np.argmin(w)
    assert w[i] * 1e3 == pytest.approx(-0.41855, rel=5e-3)
    assert t[i] == pytest.approx(0.436, abs=2e-3)


def test_biggs_sprung_mass_frequencies_and_static_deflection():
    bridge = Footbridge(25.0, 8.323e9, 2303.0, 10, 0.0)
    assert 2 * np.pi * bridge.frequencies_hz[0] == pytest.approx(30.02, abs=0.01)
    # the sprung mass (5750 kg on 1595 kN/m) as the model computes it: published w_v = 16.66 rad/s
    vehicle = BiodynamicSDOF(5750.0, 0.0, 1595e3)
    assert 2 * np.pi * vehicle.frequency_hz == pytest.approx(16.66, abs=0.01)
    assert vehicle.damping_ratio == 0.0
    # static midspan deflection under the vehicle weight: solve K w = F at midspan
    k = bridge.stiffness_matrix
    lc, _ = bridge.location_vector(12.5)
    w = np.linalg.solve(k, 5750 * 9.81 * lc[bridge.free_dofs])
    assert lc[bridge.free_dofs] @ w * 1e3 == pytest.approx(2.206, abs=1e-3)


@pytest.mark.parametrize("alpha, expected", [(0.1, 1.0965), (0.5, 1.7054), (0.617, 1.7317),
                                             (1.0, 1.5481)])
def test_moving_constant_force_matches_fryba_series(alpha, expected):
    bridge = Footbridge(25.0, 8.323e9, 2303.0, 20, 0.0)
    p = 1e4
    speed = alpha * 2 * bridge.frequencies_hz[0] * bridge.length_m
    _, w, _ = moving_load(bridge, None, p, speed, 2e-4)
    static = p * bridge.length_m**3 / (48 * bridge.flexural_rigidity_Nm2)
    assert -w.min() / static == pytest.approx(expected, rel=1e-3)


@pytest.mark.parametrize("dt", [1e-3, 5e-3, 1e-2])
def test_newmark_period_elongation_matches_closed_form(dt):
    # free vibration of mode 3 (32.34 Hz) alone: apparent f = arctan(pi f dt) / (pi dt)
    bridge = Footbridge()
    f3 = bridge.frequencies_hz[2]
    eta0 = np.zeros(bridge.modes.omega_rad_s.size)
    eta0[2] = 1e-3
    n_out = int(round(4.0 / dt)) + 1
    res = integrate(bridge, [], dt=dt, substeps=1, n_out=n_out, initial_modal_displacement=eta0)
    y = res.modal_displacement[:, 2]
    # frequency from the phase advance per step of the exact Newmark recurrence
    crossings = np.flatnonzero(np.sign(y[:-1]) != np.sign(y[1:]))
    frac = crossings + y[crossings] / (y[crossings] - y[crossings + 1])
    f_meas = (frac.size - 1) / (2 * (frac[-1] - frac[0]) * dt)
    f_pred = np.arctan(np.pi * f3 * dt) / (np.pi * dt)
    assert f_meas == pytest.approx(f_pred, rel=1e-4)
    if dt == 1e-2:  # the GUIDE §5 hazard: at 10 ms the 32.34 Hz mode reads ~22 % low
        assert f_meas < 0.79 * f3


def test_undamped_free_vibration_conserves_energy():
    bridge = Footbridge(damping_ratio=0.0)
    body = BiodynamicSDOF(61.8, 0.0, 80400.0)  # a standing pedestrian without damping
    nm = bridge.modes.omega_rad_s.size
    eta0 = np.zeros(nm)
    eta0[:3] = [2e-3, 5e-4, 1e-4]
    n_out, sub, dt = 2001, 10, 1e-3
    n = (n_out - 1) * sub + 1
    agent = Agent(body, np.full(n, 9.9), np.zeros(n), np.ones(n, bool), np.zeros(n))
    res = integrate(bridge, [agent], dt=dt, substeps=sub, n_out=n_out,
                    initial_modal_displacement=eta0)
    phi, _ = bridge.modal_shape(9.9)
    w2 = bridge.modes.omega_rad_s**2
    eta, etad = res.modal_displacement, res.modal_velocity
    z, zd = res.pedestrian_displacement_m[0], res.pedestrian_velocity_mps[0]
    energy = (0.5 * (etad**2).sum(1) + 0.5 * (w2 * eta**2).sum(1) + 0.5 * body.mass_kg * zd**2
              + 0.5 * body.stiffness_Npm * (z - eta @ phi) ** 2)
    assert np.ptp(energy) / energy[0] < 1e-9
    assert np.abs(z).max() > 1e-5  # the pedestrian really moved


@pytest.mark.parametrize("activity, extra", [("standing", {"position_m": 9.9}),
                                             ("walking", {}), ("jumping", {"position_m": 9.9})])
def test_iterative_and_coupled_agree_on_paper_scenarios(activity, extra):
    def run(**sim):
        sc = Scenario.from_dict({"simulation": {"duration_s": 22.0, **sim},
                                 "pedestrians": [{"activity": activity, **extra}]})
        return simulate(sc).pedestrian_acceleration_mps2[0]

    a = run(solver="coupled")
    b = run(solver="iterative")  # the paper's 1e-2 N
    c = run(solver="iterative", tolerance_N=1e-9, relative_tolerance=1e-12)
    rms = np.sqrt(np.mean(a**2))
    # measured: standing 0.11 %, walking 0.018 %, jumping 0.002 % at 1e-2 N; ~1e-10 tight
    assert np.sqrt(np.mean((a - b) ** 2)) / rms < 5e-3
    assert np.sqrt(np.mean((a - c) ** 2)) / rms < 1e-8


def test_iterative_reports_iterations_and_fails_loudly_when_capped():
    sc = Scenario.from_dict({"simulation": {"solver": "iterative", "duration_s": 2.0},
                             "pedestrians": [{"activity": "standing"}]})
    info = simulate(sc).solver_info
    assert 1 <= info["iterations_mean"] <= info["iterations_max"] <= 100
    from pedsense.errors import InputError
    sc = Scenario.from_dict({"simulation": {"solver": "iterative", "duration_s": 2.0,
                                            "max_iterations": 1, "tolerance_N": 1e-12},
                             "pedestrians": [{"activity": "standing"}]})
    with pytest.raises(InputError, match="did not converge"):
        simulate(sc)


def _hump_peaks(speed):
    """Phone spectrum near mode n when mode 2 rings freely under a walker without pacing forces."""
    bridge = Footbridge()
    eta0 = np.zeros(bridge.modes.omega_rad_s.size)
    eta0[1] = 5e-3
    sc = Scenario.from_dict({
        "ambient": {"force_std_N": 0.0},
        "simulation": {"sample_rate_hz": 100.0},
        "pedestrians": [{"activity": "walking", "pacing_hz": 2.0, "speed_mps": speed,
                         "force_harmonics": []}],
    })
    sim = simulate(sc, initial_modal_displacement=eta0)
    a = sim.pedestrian_acceleration_mps2[0]
    n_fft = 64 * a.size
    spec = np.abs(np.fft.rfft(a * np.hanning(a.size), n_fft))
    f = np.fft.rfftfreq(n_fft, 1 / sim.sample_rate_hz)
    return f, spec, bridge.frequencies_hz[1], bridge.length_m


@pytest.mark.parametrize("speed", [1.5, 3.3])
def test_moving_sensor_sidebands_of_mode_2_at_f2_plus_minus_v_over_l(speed):
    f, spec, f2, span = _hump_peaks(speed)
    split = speed / span  # n v / (2 L) with n = 2
    band = (f > f2 - 3 * split) & (f < f2 + 3 * split)
    fb, sb = f[band], spec[band]
    peaks = np.flatnonzero((sb[1:-1] > sb[:-2]) & (sb[1:-1] > sb[2:])) + 1
    top = np.sort(fb[peaks[np.argsort(sb[peaks])[-2:]]])
    left, right = top
    # two humps flanking f2, about v/L either side, with a trough at f2
    assert left < f2 < right
    assert (left + right) / 2 == pytest.approx(f2, abs=0.1 * split)
    assert (right - left) / 2 == pytest.approx(split, rel=0.25)
    trough = sb[np.argmin(abs(fb - f2))]
    assert trough < 0.5 * sb[peaks].max()  # measured ~0.24 at 1.5 m/s


def test_modal_kernel_matches_dense_physical_dof_solver():
    from pedsense.simulate.reference import dense_single_walker

    sc = Scenario.from_dict({
        "simulation": {"duration_s": 3.0, "time_step_s": 1e-3, "anti_alias": False},
        "bridge": {"damping_ratio": 0.02},
        "pedestrians": [{"activity": "walking", "pacing_hz": 2.0, "speed_mps": 10.0}],
    })
    ours = simulate(sc).pedestrian_acceleration_mps2[0]
    ref = dense_single_walker(sc)
    # independent assembly in physical DOFs, incl. the convective term at a high speed
    assert np.sqrt(np.mean((ours - ref) ** 2)) / np.sqrt(np.mean(ref**2)) < 1e-8


@pytest.mark.parametrize(("change", "named"), [
    ({"simulation": {"newmark_beta": 1 / 6}}, "simulation.newmark_beta"),
    ({"simulation": {"newmark_gamma": 0.6}}, "simulation.newmark_gamma"),
    ({"simulation": {"duration_s": 4.0}}, "simulation.duration_s"),
    ({"noise": {"level": 0.05}}, "noise.level"),
    ({"walker": {"start_time_s": 0.5}}, "pedestrians[0].start_time_s"),
    ({"walker": {"direction": -1}}, "pedestrians[0].direction"),
    ({"walker": {"start_m": 3.0}}, "pedestrians[0].start_m"),
    ({"walker": {"force_harmonics": [[0.4, 0.0]]}}, "pedestrians[0].force_harmonics"),
    ({"pedestrians": [{"activity": "standing"}]}, "activity = 'standing'"),
    ({"pedestrians": [{"activity": "walking"}, {"activity": "walking"}]}, "2 pedestrians"),
])
def test_dense_reference_refuses_what_it_does_not_simulate(change, named):
    from pedsense.errors import InputError
    from pedsense.simulate.reference import dense_single_walker

    walker = {"activity": "walking", "pacing_hz": 2.0, "speed_mps": 10.0, **change.get("walker", {})}
    d = {"simulation": {"duration_s": 3.0, "anti_alias": False, **change.get("simulation", {})},
         "noise": change.get("noise", {}),
         "pedestrians": change.get("pedestrians", [walker])}
    with pytest.raises(InputError, match=f"does not support .*{re.escape(named)}"):
        dense_single_walker(Scenario.from_dict(d))
