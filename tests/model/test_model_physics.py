"""The bridge and pedestrian models against closed forms the other tests do not use: the
continuous beam with a sprung mass (coupled modes), first-order perturbation and the Rayleigh
quotient (a damaged element), and one-line errors for impossible parameters."""

from __future__ import annotations

import math

import numpy as np
import pytest
import scipy.optimize

from pedsense.errors import InputError
from pedsense.model import (
    BiodynamicSDOF,
    Footbridge,
    ambient_forces,
    coupled_modes,
    crossing_frequencies_hz,
    jumping_force,
    standing_sdof,
    walking_force,
    walking_sdof,
)


# ------------------------------------------------------------------ coupled modes
def _continuous_beam_roots(bridge, body, x, guesses, damped, n_terms=4000):
    """Roots s of the sprung mass on the *continuous* simply supported beam (sine modes, no FE):

        1 / (k + c s) + 1 / (m s^2) + sum_n phi_n(x)^2 / (s^2 + 2 xi_n w_n s + w_n^2) = 0,

    phi_n = sqrt(2 / (mbar L)) sin(n pi x / L), w_n = (n pi / L)^2 sqrt(EI / mbar): the body's
    force F = (k + c s)(z - u), with m s^2 z = -F and u = H(s) F. Each root is polished from a
    guess near mode j with that mode's pole multiplied out."""
    span, ei, mbar = bridge.length_m, bridge.flexural_rigidity_Nm2, bridge.mass_per_length_kgm
    n = np.arange(1, n_terms + 1)
    w = (n * np.pi / span) ** 2 * math.sqrt(ei / mbar)
    phi2 = 2 / (mbar * span) * np.sin(n * np.pi * x / span) ** 2
    a0, b0 = bridge.rayleigh_coefficients if damped else (0.0, 0.0)
    c = body.damping_Nspm if damped else 0.0
    k, m = body.stiffness_Npm, body.mass_kg
    roots = []
    for j, s0 in enumerate(guesses):
        def f(s, j=j):
            d = s * s + (a0 + b0 * w * w) * s + w * w
            return (1 / (k + c * s) + 1 / (m * s * s) + np.sum(phi2 / d)) * d[j] * (k + c * s) * m * s * s
        roots.append(scipy.optimize.newton(f, s0, x1=s0 * 1.001, tol=1e-13, maxiter=500))
    return np.array(roots)


@pytest.mark.parametrize("ei, mass, x, xi", [
    (1.389e9, 60.0, 9.9, 0.0),     # the paper's standing case
    (1.389e9, 250.0, 5.0, 0.01),   # the heaviest body, Rayleigh damping on the bridge
    (3.548e9, 250.0, 12.0, 0.0),   # §4.4 case 1: f_b1 = the body's 5.741 Hz (a tuned damper)
    (3.548e9, 60.0, 12.0, 0.02),
])
def test_coupled_modes_match_the_continuous_beam_with_a_sprung_mass(ei, mass, x, xi):
    """Measured: frequencies within 3e-8 (mode 1) to 2.1e-6 (mode 3, the 40-element FE's own
    error), damping ratios within 3e-6 relative; undamped frequencies likewise."""
    bridge = Footbridge(flexural_rigidity_Nm2=ei, elements=40, damping_ratio=xi)
    body = standing_sdof(mass)
    cm = coupled_modes(bridge, [(body, x)])
    w = 2 * np.pi * cm.frequencies_hz
    s = _continuous_beam_roots(bridge, body, x, 1j * w - w * cm.damping_ratios, damped=True)
    np.testing.assert_allclose(cm.frequencies_hz, s.imag / (2 * np.pi), rtol=5e-6)
    np.testing.assert_allclose(cm.damping_ratios, -s.real / np.abs(s), rtol=2e-5, atol=1e-9)
    su = _continuous_beam_roots(bridge, body, x, 2j * np.pi * cm.undamped_frequencies_hz,
                                damped=False)
    np.testing.assert_allclose(cm.undamped_frequencies_hz, su.imag / (2 * np.pi), rtol=5e-6)


def test_a_tuned_body_splits_the_undamped_mode_as_a_tuned_mass_damper():
    """Without dampers, a body tuned to f_b1 splits it into f (1 -/+ sqrt(mu)/2) to first order,
    mu = m phi(x)^2 the modal mass ratio; coupled_modes reports the bridge-dominated one of the
    pair (here the upper). With the body's 69 % damping there is one mode, below f_b1."""
    bridge = Footbridge(flexural_rigidity_Nm2=3.548e9)
    body = standing_sdof(60.0)
    f1 = bridge.frequencies_hz[0]
    mu = body.mass_kg * 2 / (bridge.mass_per_length_kgm * bridge.length_m)  # at midspan
    cm = coupled_modes(bridge, [(body, bridge.length_m / 2)])
    assert cm.undamped_frequencies_hz[0] == pytest.approx(f1 * (1 + math.sqrt(mu) / 2), rel=5e-3)
    assert cm.frequencies_hz[0] < f1


def test_modes_are_mass_normalised_and_diagonalise_the_stiffness():
    b = Footbridge(elements=12).with_stiffness_loss(3, 0.3)
    phi = b.modes.phi_full[b.free_dofs]
    np.testing.assert_allclose(phi.T @ b.mass_matrix @ phi, np.eye(phi.shape[1]), atol=1e-10)
    np.testing.assert_allclose(phi.T @ b.stiffness_matrix @ phi, np.diag(b.modes.omega_rad_s**2),
                               rtol=1e-9, atol=1e-6 * b.modes.omega_rad_s[0] ** 2)


# ------------------------------------------------------------------ a damaged element
def _sine_energy_share(span, a, b, n):
    """Share of mode n's bending energy (curvature ~ sin(n pi x / L)) in [a, b]."""
    k = n * np.pi / span
    return (2 / span) * ((b - a) / 2 - (np.sin(2 * k * b) - np.sin(2 * k * a)) / (4 * k))


@pytest.mark.parametrize("elements, element", [(10, 4), (10, 2), (10, 0), (40, 17)])
def test_stiffness_loss_shifts_frequencies_as_first_order_perturbation_predicts(elements, element):
    """A loss delta of EI in [a, b] changes w_n^2 by -delta * (energy share in [a, b]) to first
    order: f_n'/f_n - 1 = sqrt(1 - delta s_n) - 1. At delta = 1 % the FE shift is 1.006-1.010
    times that (the second-order term, about 1 + delta), for each of modes 1-3."""
    delta = 0.01
    b = Footbridge(elements=elements)
    d = b.with_stiffness_loss(element, delta)
    le = b.length_m / elements
    n = np.arange(1, 4)
    share = _sine_energy_share(b.length_m, element * le, (element + 1) * le, n)
    predicted = np.sqrt(1 - delta * share) - 1
    shift = d.frequencies_hz[:3] / b.frequencies_hz[:3] - 1
    np.testing.assert_allclose(shift / predicted, 1.0, atol=0.015)
    assert np.all(shift / predicted >= 1.0)  # the Rayleigh quotient bounds w1 from above


def test_the_damaged_first_frequency_lies_below_its_rayleigh_quotient():
    """Rayleigh: w1^2 of the damaged beam <= phi0^T K_d phi0 / phi0^T M phi0 for the healthy
    mode phi0, with equality to O(delta^2); here a 30 % loss in the element at midspan."""
    b = Footbridge(elements=11)
    d = b.with_stiffness_loss(5, 0.3)
    phi0 = b.modes.phi_full[b.free_dofs, 0]
    rq = phi0 @ d.stiffness_matrix @ phi0 / (phi0 @ d.mass_matrix @ phi0)
    w1 = d.modes.omega_rad_s[0]
    assert w1**2 <= rq
    assert (rq - w1**2) / w1**2 < 0.3**2  # second order in the loss
    share = _sine_energy_share(b.length_m, 5 * 3.0, 6 * 3.0, 1)
    assert rq / b.modes.omega_rad_s[0] ** 2 == pytest.approx(1 - 0.3 * share, rel=2e-3)


# ------------------------------------------------------------------ impossible parameters
@pytest.mark.parametrize("call, says", [
    (lambda: walking_force(np.zeros(3), -60.0, 2.0),  # returned -470.88 N, silently
     "pedestrian mass_kg must be between 20 and 250 kg, got -60"),
    (lambda: walking_force(np.zeros(3), 60.0, math.nan), "pacing_hz must be between 1.0 and 3.5"),
    (lambda: walking_force(np.zeros(3), 60.0, 2.0, ((0.4, math.nan),)),
     "walking force harmonics must be finite"),
    (lambda: jumping_force(np.zeros(3), math.nan), "mass_kg must be between 20 and 250 kg, got nan"),
    (lambda: jumping_force(np.zeros(3), 60.0, start_s=math.nan),  # was all zeros
     "jump start_s must be a finite time in seconds, got nan"),
    (lambda: jumping_force(np.zeros(3), 60.0, jumps=1.5),  # ran 1.5 jumps as 2
     "jumps must be a whole number >= 0, got 1.5"),
    (lambda: BiodynamicSDOF(61.8, 3096.0, math.inf), "pedestrian model needs mass > 0"),
    (lambda: Footbridge(length_m="33"), "bridge.length_m must be a number, got '33'"),  # TypeError
    (lambda: Footbridge(elements=10.5), "bridge.elements must be an integer from 2 to 400, got 10.5"),
    (lambda: Footbridge(element_stiffness_factors=(1,) * 9 + ("x",)),  # ValueError from float()
     "bridge.element_stiffness_factors must be numbers"),
    (lambda: Footbridge().with_stiffness_loss(1.5, 0.1), "element 1.5 does not exist (0..9)"),
    (lambda: Footbridge().with_stiffness_loss(True, 0.1), "element True does not exist"),
    (lambda: coupled_modes(Footbridge(), [(standing_sdof(60), 9.9)], n_modes=0),  # gave []
     "n_modes must be an integer from 1 to 20 (the FE modes of 10 elements), got 0"),
    (lambda: coupled_modes(Footbridge(), [(standing_sdof(60), 9.9)], n_modes=50),
     "n_modes must be an integer from 1 to 20"),
    (lambda: coupled_modes(Footbridge(), [(standing_sdof(60), 33.5)]), "position 33.5 m is off the span"),
    (lambda: crossing_frequencies_hz(Footbridge(), walking_sdof(60, 2.0), n_points=0),  # IndexError
     "n_points must be an integer >= 2, got 0"),
    (lambda: ambient_forces(-1, 9, 1.0, np.random.default_rng(0)),  # numpy's ValueError
     "ambient n_samples must be a whole number >= 0, got -1"),
])
def test_impossible_model_parameters_are_one_line_input_errors(call, says):
    with pytest.raises(InputError) as exc:
        call()
    assert says in str(exc.value) and "\n" not in str(exc.value)


def test_a_whole_float_element_count_is_that_many_elements():
    """Footbridge(elements=10.0) passed the check and then failed in range() with a TypeError."""
    b = Footbridge(elements=10.0)
    assert b.elements == 10 and isinstance(b.elements, int)
    np.testing.assert_array_equal(b.frequencies_hz, Footbridge().frequencies_hz)
