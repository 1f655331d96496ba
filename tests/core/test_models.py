"""Models against the paper's numbers (GUIDE §4) and closed forms."""

import re

import numpy as np
import pytest

from pedsense.errors import InputError
from pedsense.model import (
    GAITS,
    Footbridge,
    jumping_force,
    standing_sdof,
    walking_force,
    walking_sdof,
)
from pedsense.model.coupled_modes import coupled_modes


def rel(a, b):
    return abs(a - b) / abs(b)


def test_standing_pedestrian_matches_paper_section_3_1():
    p = standing_sdof(60.0)
    assert p.mass_kg == pytest.approx(61.8)
    assert p.damping_Nspm == pytest.approx(3096.0)
    assert p.stiffness_Npm == pytest.approx(80400.0)
    assert p.frequency_hz == pytest.approx(5.741, abs=5e-4)


def test_walking_pedestrian_matches_paper_section_3_1():
    p = walking_sdof(60.0, 2.0)
    assert p.mass_kg == pytest.approx(38.55, abs=5e-3)
    assert p.damping_Nspm == pytest.approx(730.2, abs=0.05)
    assert p.stiffness_Npm == pytest.approx(12313, abs=1)
    assert p.frequency_hz == pytest.approx(2.845, abs=5e-4)


def test_table2_gaits():
    assert {k: (g.pacing_hz, g.speed_mps) for k, g in GAITS.items()} == {
        "slow": (1.7, 1.1), "normal": (2.0, 1.5), "fast": (2.3, 2.2), "jog": (2.5, 3.3)}


@pytest.mark.parametrize(
    "ei, expected",
    [
        (1.389e9, (3.593, 14.373, 32.353)),
        (3.548e9, (5.741, 22.965, 51.693)),
        (8.711e8, (2.845, 11.379, 25.614)),
        (4.307e8, (2.000, 8.001, 18.010)),
    ],
)
def test_bridge_frequencies_match_paper_within_0_05_percent(ei, expected):
    f = Footbridge(flexural_rigidity_Nm2=ei).frequencies_hz[:3]
    for got, want in zip(f, expected, strict=True):
        assert rel(got, want) < 5e-4


def test_fe_converges_to_closed_form_with_element_count():
    errs = []
    for n in (4, 8, 16, 32):
        b = Footbridge(elements=n)
        errs.append(np.abs(b.frequencies_hz[:3] / b.analytic_frequencies_hz(3) - 1))
    errs = np.array(errs)
    # monotone convergence of every mode; Hermitian elements converge as h^4
    assert np.all(np.diff(errs, axis=0) < 0)
    assert errs[-1].max() < 1e-5
    assert errs[1, 2] / errs[2, 2] > 10  # doubling elements cuts mode-3 error > 10x


def test_mass_matrix_integrates_total_mass():
    b = Footbridge()
    # a rigid unit translation field (all w = 1, theta = 0) on the global system has mass m L
    k_g, m_g = b._global_matrices
    u = np.zeros(b.n_global_dofs)
    u[0::2] = 1.0
    assert u @ m_g @ u == pytest.approx(b.mass_per_length_kgm * b.length_m)


def test_rayleigh_damping_equal_on_modes_1_and_2_and_grows_above():
    b = Footbridge(damping_ratio=0.02)
    xi = b.modal_damping_ratios
    assert xi[0] == pytest.approx(0.02) and xi[1] == pytest.approx(0.02)
    assert xi[2] / 0.02 == pytest.approx(1.9, abs=0.05)  # GUIDE §5
    assert xi[3] / 0.02 == pytest.approx(3.3, abs=0.1)
    assert np.all(Footbridge().damping_matrix == 0)


def test_shape_functions_interpolate_mode_shape_and_slope():
    b = Footbridge(elements=40)
    x = np.linspace(0, b.length_m, 37)
    phi1 = np.array([b.modal_shape(xx)[0][0] for xx in x])
    dphi1 = np.array([b.modal_shape(xx)[1][0] for xx in x])
    amp = np.sqrt(2 / (b.mass_per_length_kgm * b.length_m))  # mass-normalised sine mode
    np.testing.assert_allclose(phi1, amp * np.sin(np.pi * x / b.length_m), atol=1e-5 * amp)
    np.testing.assert_allclose(
        dphi1, amp * np.pi / b.length_m * np.cos(np.pi * x / b.length_m), atol=1e-3 * amp)


def test_standing_pedestrian_lowers_first_frequency_as_guide_states():
    cm = coupled_modes(Footbridge(), [(standing_sdof(60), 9.9)])
    assert cm.frequencies_hz[0] == pytest.approx(3.568, abs=1e-3)
    assert cm.undamped_frequencies_hz[0] == pytest.approx(3.560, abs=1e-3)
    assert cm.damping_ratios[0] == pytest.approx(0.0016, abs=2e-4)


def test_walking_force_harmonics_and_mean():
    """Eq. (4) with the paper's [42] values written out: alpha = 0.4, 0.1, 0.1 and
    phi = 0, pi/2, pi/2, F = M g + sum_i M g alpha_i sin(2 pi i f_p t - phi_i)."""
    fs = 1000.0
    t = np.arange(0, 10, 1 / fs)
    f = walking_force(t, 60.0, 2.0)
    assert f.mean() == pytest.approx(60 * 9.81, rel=1e-3)
    spec = np.abs(np.fft.rfft(f - f.mean())) * 2 / t.size
    freqs = np.fft.rfftfreq(t.size, 1 / fs)
    for k, alpha in ((1, 0.4), (2, 0.1), (3, 0.1)):
        assert spec[np.argmin(abs(freqs - 2 * k))] == pytest.approx(alpha * 60 * 9.81, rel=1e-3)
    # the phases: sample by sample against Eq. (4) ...
    mass, fp = 60.0, 2.0
    w = mass * 9.81
    paper = ((0.4, 0.0), (0.1, np.pi / 2), (0.1, np.pi / 2))
    expected = w + sum(w * a * np.sin(2 * np.pi * i * fp * t - phi)
                       for i, (a, phi) in enumerate(paper, start=1))
    assert np.max(np.abs(f - expected)) < 1e-9 * w
    # ... and read from the spectrum: a whole number of cycles, so i f_p sits on a bin and
    # sin(w t - phi) has the rfft phase -pi/2 - phi (phi_2 = +pi/2 gives -pi, i.e. pi)
    x = np.fft.rfft(f - w)
    for i, (_, phi) in enumerate(paper, start=1):
        k = int(np.argmin(abs(freqs - i * fp)))
        dphase = np.angle(x[k] * np.exp(1j * (np.pi / 2 + phi)))  # 0 when the phase is right
        assert abs(dphase) < 1e-6, (i, dphase)


def test_jumping_force_single_jump_then_zero():
    """Eq. (2), A_i exp(-(t - t_i)^2 / (2 b_i^2)) with A_i = alpha_i M g, and Table 1:
    (alpha, b, t) = (2.795, 0.07 s, 0.232 s) and (1.4588, 0.06 s, 0.306 s); the paper's single
    jump is applied over 0-0.5 s (section 3.3), so T = 0.5 s."""
    from math import erf, exp, pi, sqrt

    mass, g, cycle = 60.0, 9.81, 0.5
    table1 = ((2.795, 0.07, 0.232), (1.4588, 0.06, 0.306))

    def eq2(tau):
        return sum(a * mass * g * exp(-((tau - tc) ** 2) / (2 * b**2)) for a, b, tc in table1)

    dt = 1e-4
    t = np.arange(0, 2, dt)
    f = jumping_force(t, 60.0)
    assert np.all(f[t >= 0.5] == 0)
    assert t[np.argmax(f)] == pytest.approx(0.24, abs=0.02)
    assert f.max() > 2.795 * 60 * 9.81  # overlapping Gaussians
    # F at the two centres: each peak's own height plus the other Gaussian's tail there
    f1, f2 = jumping_force(np.array([0.232, 0.306]), mass)
    assert f1 == pytest.approx(eq2(0.232), rel=1e-9)  # 2046.5 N
    assert f2 == pytest.approx(eq2(0.306), rel=1e-9)  # 1799.5 N
    # impulse of the cycle, closed form of Eq. (2) truncated to [0, T]:
    # sum_i A_i b_i sqrt(pi/2) [erf((T - t_i)/(sqrt(2) b_i)) + erf(t_i/(sqrt(2) b_i))] = 417.57 N s
    # (it would be 1/sqrt(2) of that with an exponent (t - t_i)^2 / b_i^2)
    impulse = sum(a * mass * g * b * sqrt(pi / 2)
                  * (erf((cycle - tc) / (sqrt(2) * b)) + erf(tc / (sqrt(2) * b)))
                  for a, b, tc in table1)
    assert f.sum() * dt == pytest.approx(impulse, rel=1e-4)
    # and sample by sample over the cycle
    on = t < cycle
    assert np.max(np.abs(f[on] - np.array([eq2(x) for x in t[on]]))) < 1e-9 * eq2(0.232)
    rep = jumping_force(t, 60.0, jumps=3, jumping_hz=2.0)
    assert np.count_nonzero(rep[t >= 1.5]) == 0 and rep[(t > 1.0) & (t < 1.5)].max() > 0
    assert rep.sum() * dt == pytest.approx(3 * impulse, rel=1e-4)


@pytest.mark.parametrize("bad, says", [
    (lambda: standing_sdof(-5), "pedestrian mass_kg must be between 20 and 250 kg, got -5"),
    (lambda: walking_sdof(60, 5.0), "pacing_hz must be between 1.0 and 3.5 Hz, got 5.0"),
    (lambda: Footbridge(length_m=-1), "bridge.length_m = -1 m is outside the physical range"),
    (lambda: Footbridge(elements=1), "bridge.elements must be an integer from 2 to 400, got 1"),
    (lambda: jumping_force(np.zeros(3), 60, jumping_hz=3.0),
     "jumping_hz must be between 0.2 and 2 Hz"),
])
def test_impossible_parameters_raise_input_error(bad, says):
    with pytest.raises(InputError, match=re.escape(says)):
        bad()


def test_stiffness_loss_in_the_middle_element_lowers_modes_1_and_3_most():
    b = Footbridge()
    d = b.with_stiffness_loss(4, 0.10)
    assert d.element_stiffness_factors[4] == pytest.approx(0.9)
    shift = d.frequencies_hz[:3] / b.frequencies_hz[:3] - 1
    # element 5 of 10 sits at midspan: a node of mode 2, antinode of modes 1 and 3
    assert shift[0] < -0.009 and shift[2] < -0.006 and abs(shift[1]) < 0.002
    with pytest.raises(InputError, match=re.escape("element 10 does not exist (0..9)")):
        b.with_stiffness_loss(10, 0.1)
