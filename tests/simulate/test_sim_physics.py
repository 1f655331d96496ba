"""The solvers against physics the other tests leave open: the damping a free vibration really
shows, the discrete energy balance with damping and a jump, the body's transmissibility, several
bodies against an independent dense solver, the free vibration a moving force leaves behind,
mirror symmetry of a crossing, and the ambient force's level."""

from __future__ import annotations

import math

import numpy as np
import pytest

from pedsense.model import Footbridge, jumping_force, standing_sdof
from pedsense.simulate import Scenario, simulate
from pedsense.simulate.solver import Agent, integrate


def _fixed(model, x, n, force=None):
    return Agent(model, np.full(n, x), np.zeros(n), np.ones(n, bool),
                 np.zeros(n) if force is None else force)


# ------------------------------------------------------------------ damping obtained
@pytest.mark.parametrize("mode", [0, 1, 2])
def test_free_vibration_decays_at_the_rayleigh_damping_ratio(mode):
    """xi = 2 % on modes 1-2 (Eq. 8) and, with w_n ~ n^2, xi_n = xi (4/n^2 + n^2)/5 above:
    1.889 xi on mode 3. Measured from the log decrement of successive peaks of a free
    vibration at a deck point: measured 0.002 %, 0.03 % and 0.13 % low for modes 1, 2, 3."""
    xi = 0.02
    bridge = Footbridge(damping_ratio=xi)
    n = mode + 1
    expected = xi * (4 / n**2 + n**2) / 5
    f = bridge.frequencies_hz[mode]
    eta0 = np.zeros(bridge.modes.omega_rad_s.size)
    eta0[mode] = 1e-3
    dt, cycles = 5e-4, 12
    n_out = int(cycles / f / dt)
    res = integrate(bridge, [], dt=dt, substeps=1, n_out=n_out, stations_m=[7.0],
                    initial_modal_displacement=eta0)
    y = res.station_displacement_m[0]
    # peaks, refined by a parabola through the three samples around each
    i = np.flatnonzero((y[1:-1] > y[:-2]) & (y[1:-1] >= y[2:])) + 1
    y0, y1, y2 = y[i - 1], y[i], y[i + 1]
    peak = y1 - (y2 - y0) ** 2 / (8 * (y2 - 2 * y1 + y0))
    delta = np.log(peak[0] / peak[-1]) / (peak.size - 1)
    measured = delta / math.sqrt(4 * math.pi**2 + delta**2)
    assert measured == pytest.approx(expected, rel=2e-3)


# ------------------------------------------------------------------ energy balance
@pytest.mark.parametrize("solver", ["coupled", "iterative"])
def test_energy_balance_with_a_jump_and_every_damper(solver):
    """Newmark average acceleration keeps a discrete energy balance exactly: over each step,
    dE = F_bar du_c - dt (v_bar^T C v_bar + c (z'_bar - u'_c_bar)^2), with E the bridge's
    modal kinetic + strain energy plus the body's kinetic and spring energy. So the jump's
    work sum F_bar du_c equals E at the end plus everything the bridge's Rayleigh damping and
    the body's damper dissipated."""
    bridge = Footbridge(damping_ratio=0.02)
    body = standing_sdof(60.0)
    x, dt = 9.9, 5e-4
    n = 4001  # 2 s: the jump over 0-0.5 s, then free
    force = jumping_force(np.arange(n) * dt, 60.0)
    res = integrate(bridge, [_fixed(body, x, n, force)], dt=dt, substeps=1, n_out=n,
                    solver=solver, tolerance_N=1e-10, relative_tolerance=1e-13)
    phi, _ = bridge.modal_shape(x)
    w2 = bridge.modes.omega_rad_s ** 2
    a0, b0 = bridge.rayleigh_coefficients
    eta, etad = res.modal_displacement, res.modal_velocity
    z, zd = res.pedestrian_displacement_m[0], res.pedestrian_velocity_mps[0]
    u, ud = eta @ phi, etad @ phi
    energy = (0.5 * (etad**2).sum(1) + 0.5 * (w2 * eta**2).sum(1) + 0.5 * body.mass_kg * zd**2
              + 0.5 * body.stiffness_Npm * (z - u) ** 2)
    mid = lambda a: 0.5 * (a[1:] + a[:-1])  # noqa: E731
    work = np.sum(mid(force) * np.diff(u))
    vbar = mid(etad)
    dissipated = dt * (np.sum((a0 + b0 * w2) * vbar**2) + body.damping_Nspm * np.sum(mid(zd - ud) ** 2))
    assert work > 0.5  # joules: the jump does real work (0.82 J)
    assert energy[-1] > 0.01 * work  # and some is still in the bridge at the end
    assert energy[-1] + dissipated == pytest.approx(work, rel=1e-9)  # measured 1e-12


# ------------------------------------------------------------------ transmissibility
def test_phone_over_deck_is_the_standing_bodys_transmissibility():
    """Under ambient excitation the phone (body mass) and a deck station at the same point are
    tied by the body's own equation: Z/U = (k + i c w)/(k - m w^2 + i c w) at every frequency,
    whatever the bridge does. 1.247 at f_b1 (the body amplifies mode 1, as the paper's Fig. 4
    shows), 0.574 at f_b2 and 0.249 at f_b3 (its 'weak low-pass'). Both signals upward
    positive. Measured: within 0.17 % (median over 1-40 Hz), 0.15 / 0.10 / 0.03 % at the modes.
    With anti_alias = false the deck's point samples carry modes 4 and up folded into the band
    (the body filters them out of the phone), and the ratio is 70-90 % off between the modes."""
    from scipy.signal import csd, welch

    x = 9.9
    sc = Scenario.from_dict({"simulation": {"duration_s": 22.0, "stations_m": [x]},
                             "pedestrians": [{"activity": "standing", "position_m": x}]})
    sim = simulate(sc)
    phone, deck = sim.pedestrian_acceleration_mps2[0], sim.bridge_acceleration_mps2[0]
    f, pxy = csd(deck, phone, fs=100.0, nperseg=1100)
    _, pxx = welch(deck, fs=100.0, nperseg=1100)
    m, c, k = 61.8, 3096.0, 80400.0  # Eq. (1), 60 kg
    w = 2 * np.pi * f
    t = (k + 1j * c * w) / (k - m * w**2 + 1j * c * w)
    err = np.abs(pxy / pxx / t - 1)
    band = (f > 1) & (f < 40)
    assert np.median(err[band]) < 0.005
    for fb, magnitude in ((3.568, 1.247), (14.35, 0.574), (32.33, 0.249)):
        j = int(np.argmin(abs(f - fb)))
        assert abs(t[j]) == pytest.approx(magnitude, abs=0.005)
        assert err[j] < 0.01, fb


# ------------------------------------------------------------------ several bodies
def test_three_bodies_match_a_dense_physical_dof_solver():
    """Two standing bodies and a jumper, solved in the modal basis with the Sherman-Morrison-
    Woodbury update (coupled) and by a dense Newmark on the physical DOFs plus the three body
    DOFs (one constant matrix, numpy.linalg.solve): the same numbers to 1e-9."""
    bridge = Footbridge(damping_ratio=0.01)
    dt, n = 1e-3, 1501
    t = np.arange(n) * dt
    bodies = [(standing_sdof(60.0), 9.9, np.zeros(n)), (standing_sdof(90.0), 20.3, np.zeros(n)),
              (standing_sdof(75.0), 26.0, jumping_force(t, 75.0, 0.2))]
    amb = np.random.default_rng(5).standard_normal((n, bridge.elements - 1))
    res = integrate(bridge, [_fixed(m, x, n, f) for m, x, f in bodies], dt=dt, substeps=1,
                    n_out=n, ambient_N=amb, solver="coupled")
    # dense: [bridge free DOFs | z_1 z_2 z_3]
    free = bridge.free_dofs
    nb, p = free.size, len(bodies)
    mm = np.zeros((nb + p, nb + p))
    cc = np.zeros_like(mm)
    kk = np.zeros_like(mm)
    mm[:nb, :nb], cc[:nb, :nb], kk[:nb, :nb] = (bridge.mass_matrix, bridge.damping_matrix,
                                                bridge.stiffness_matrix)
    lcs = []
    for i, (m, x, _) in enumerate(bodies):
        lc = bridge.location_vector(x)[0][free]
        lcs.append(lc)
        j = nb + i
        mm[j, j] = m.mass_kg
        for mat, coef in ((kk, m.stiffness_Npm), (cc, m.damping_Nspm)):
            mat[:nb, :nb] += coef * np.outer(lc, lc)
            mat[:nb, j] -= coef * lc
            mat[j, :nb] -= coef * lc
            mat[j, j] += coef
    vert = np.searchsorted(free, np.arange(2, 2 * bridge.elements, 2))

    def load(k):  # ambient row j is held over (t_j, t_j+1], row 0 also at t = 0
        f = np.zeros(nb + p)
        f[vert] = amb[max(k - 1, 0)]
        for lc, (_, _, jf) in zip(lcs, bodies, strict=True):
            f[:nb] += lc * jf[k]
        return f

    a0, a1 = 4 / dt**2, 2 / dt
    keff = kk + a0 * mm + a1 * cc
    q, v = np.zeros(nb + p), np.zeros(nb + p)
    a = np.linalg.solve(mm, load(0) - cc @ v - kk @ q)
    z_acc = np.zeros((p, n))
    z_acc[:, 0] = a[nb:]
    for k in range(1, n):
        rhs = load(k) + mm @ (a0 * q + 4 / dt * v + a) + cc @ (a1 * q + v)
        qn = np.linalg.solve(keff, rhs)
        an = a0 * (qn - q) - 4 / dt * v - a
        v = a1 * (qn - q) - v
        q, a = qn, an
        z_acc[:, k] = a[nb:]
    scale = np.abs(z_acc).max()
    assert np.abs(res.pedestrian_acceleration - z_acc).max() < 1e-9 * scale


# ------------------------------------------------------------------ after a moving force
@pytest.mark.parametrize("alpha", [0.25, 0.5])
def test_free_vibration_left_by_a_moving_force_matches_the_closed_form(alpha):
    """Mode 1 under P phi_1(vt) for 0 <= t <= T = L/v, then nothing (the force leaves at the
    support): with W = pi v / L and A = sqrt(2/(mbar L)), eta = P A/(w^2 - W^2)(sin Wt -
    (W/w) sin wt) while on, so the free amplitude after it is
    P A W/(w |w^2 - W^2|) sqrt(sin^2 wT + (1 + cos wT)^2)."""
    bridge = Footbridge(25.0, 8.323e9, 2303.0, 20, 0.0)
    p, span = 1e4, bridge.length_m
    w = bridge.modes.omega_rad_s[0]
    speed = alpha * 2 * (w / (2 * np.pi)) * span
    dt = 2e-4
    t_on = span / speed
    n = int(round((t_on + 2 * 2 * np.pi / w) / dt)) + 1
    t = np.arange(n) * dt
    x = speed * t
    on = x <= span
    agent = Agent(None, np.clip(x, 0, span), np.where(on, speed, 0.0), on, np.where(on, p, 0.0))
    res = integrate(bridge, [agent], dt=dt, substeps=1, n_out=n)
    eta = res.modal_displacement[:, 0]
    etad = res.modal_velocity[:, 0]
    after = t > t_on + dt
    amplitude = np.sqrt(eta[after] ** 2 + (etad[after] / w) ** 2)
    big_w = np.pi * speed / span
    amp_a = math.sqrt(2 / (bridge.mass_per_length_kgm * span))
    closed = (p * amp_a * big_w / (w * abs(w**2 - big_w**2))
              * math.sqrt(math.sin(w * t_on) ** 2 + (1 + math.cos(w * t_on)) ** 2))
    assert np.ptp(amplitude) < 1e-6 * amplitude.mean()  # undamped: free vibration only
    assert amplitude.mean() == pytest.approx(closed, rel=1e-5)  # measured 1.4e-7, 4.3e-7
    assert np.all(res.contact_force_N[0][~on] == 0)


# ------------------------------------------------------------------ mirror symmetry
def test_a_crossing_from_the_right_mirrors_the_crossing_from_the_left():
    """The span is symmetric: a walker entering at x = L with direction -1 (negative velocity
    in the convective term) records exactly what one entering at x = 0 does. Without ambient
    force, so nothing else breaks the symmetry."""
    def phone(direction):
        sc = Scenario.from_dict({"ambient": {"force_std_N": 0.0},
                                 "simulation": {"sample_rate_hz": 100.0},
                                 "pedestrians": [{"activity": "walking", "gait": "jog",
                                                  "direction": direction}]})
        sim = simulate(sc)
        return sim.pedestrian_acceleration_mps2[0], sim.pedestrian_position_m[0]

    left, x_left = phone(1)
    right, x_right = phone(-1)
    np.testing.assert_allclose(x_right, 33.0 - x_left, atol=1e-9)
    assert np.abs(right - left).max() < 1e-7 * np.abs(left).max()


# ------------------------------------------------------------------ ambient level
def test_ambient_response_level_matches_white_noise_theory_and_scales_with_the_rate():
    """N(0, sigma^2) on each interior vertical DOF, held over each output sample Dt, is a force
    of two-sided PSD sigma^2 Dt sinc^2(f Dt) per DOF. Mode 1's modal force has PSD
    S = sigma^2 Dt sum_i phi_1(x_i)^2, and a damped mode answers with var(eta) = S / (4 xi w^3)
    (S per Hz, two-sided). So the response level depends on the output rate: half the variance
    at 200 Hz than at 100 Hz (documented in docs/simulation.md). Seeded; over 1500 s the
    estimate's own scatter is ~4 %: measured +6.2 % (100 Hz), -1.5 % (200 Hz), ratio 0.465."""
    xi, sigma = 0.05, 1.0
    bridge = Footbridge(damping_ratio=xi)
    w = bridge.modes.omega_rad_s[0]
    phi_nodes = bridge.modes.phi_full[2:2 * bridge.elements:2, 0]
    variances = {}
    for rate, seed in ((100.0, 1), (200.0, 2)):
        step = 1 / rate
        sub = int(round(step / 1e-3))
        n_out = int(1500 * rate)
        amb = sigma * np.random.default_rng(seed).standard_normal((n_out, bridge.elements - 1))
        res = integrate(bridge, [], dt=step / sub, substeps=sub, n_out=n_out, ambient_N=amb)
        eta = res.modal_displacement[int(20 * rate):, 0]  # past the start-up
        sinc2 = np.sinc(w / (2 * np.pi) * step) ** 2
        psd = sigma**2 * step * sinc2 * np.sum(phi_nodes**2)
        theory = psd / (4 * xi * w**3)  # = (S / 2 pi) * pi / (2 xi w^3), S per Hz
        variances[rate] = np.var(eta)
        assert np.var(eta) == pytest.approx(theory, rel=0.12)
    assert variances[200.0] / variances[100.0] == pytest.approx(0.5, rel=0.15)
