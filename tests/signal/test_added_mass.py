"""Empty-bridge frequency from the coupled one (GUIDE §4 numbers)."""

import numpy as np
import pytest

from pedsense.errors import InputError
from pedsense.signal.added_mass import (
    dynamic_mass_kg,
    empty_bridge_frequency_hz,
    person_load_nodes_kg,
    prior_empty_bridge_frequency_hz,
    standing_pedestrian,
)

PAPER = {"pedestrian_mass_kg": 60.0, "position_m": 9.9, "span_m": 33.0,
         "bridge_mass_per_length_kgm": 224.0}


def test_guide_coupled_frequencies_map_back_to_the_empty_bridge():
    # damped coupled 3.568 Hz and undamped 3.560 Hz -> empty 3.593 Hz (FE: 3.5919)
    assert empty_bridge_frequency_hz(3.568, **PAPER) == pytest.approx(3.593, rel=1e-3)
    m, _c, k = standing_pedestrian(60.0)
    assert empty_bridge_frequency_hz(3.560, pedestrian=(m, 0.0, k), **PAPER) == pytest.approx(
        3.593, rel=1e-3)


def test_rigid_mass_limit_and_node_position():
    m = 61.8
    f = empty_bridge_frequency_hz(3.568, pedestrian=(m, 0.0, np.inf), **PAPER)
    phi2 = np.sin(np.pi * 9.9 / 33.0) ** 2
    assert f == pytest.approx(3.568 * np.sqrt(1 + m * phi2 / (224 * 33 / 2)), rel=1e-12)
    # at a node of mode 2 the pedestrian does not shift mode 2
    at_node = dict(PAPER, position_m=16.5)
    assert empty_bridge_frequency_hz(14.35, mode=2, **at_node) == pytest.approx(14.35, rel=1e-12)


def test_dynamic_mass_below_resonance_exceeds_static_mass():
    m, c, k = standing_pedestrian(60.0)
    assert dynamic_mass_kg(0.0, m, c, k).real == pytest.approx(m)
    assert dynamic_mass_kg(3.56, m, 0.0, k).real == pytest.approx(m / (1 - (3.56 / 5.741) ** 2), rel=2e-3)


def test_bad_inputs():
    with pytest.raises(InputError, match="position 40.0 m is off the 33.0 m span"):
        empty_bridge_frequency_hz(3.5, **dict(PAPER, position_m=40.0))
    with pytest.raises(InputError, match="span and bridge mass per length must be positive"):
        empty_bridge_frequency_hz(3.5, **dict(PAPER, bridge_mass_per_length_kgm=0.0))


@pytest.mark.parametrize(("span", "ei", "mb", "mass", "pacing"), [
    (33.0, 1.389e9, 224.0, 60.0, 2.0), (33.0, 1.389e9, 224.0, 100.0, 1.7),
    (20.0, 5.0e8, 160.0, 90.0, 2.3),
])
def test_walker_crossing_mean_maps_back_to_the_empty_bridge(span, ei, mb, mass, pacing):
    # the phi^2-weighted crossing mean of the coupled eigenfrequencies (model layer) against the
    # 3/4 rule with the walking body model: measured residual <= 0.003 % for shifts of 0.04-0.3 %
    from pedsense.model import Footbridge, walking_sdof
    from pedsense.model.coupled_modes import crossing_frequencies_hz
    from pedsense.signal.added_mass import CROSSING_PHI_SQUARED, walking_pedestrian

    bridge = Footbridge(span, ei, mb, 10, 0.0)
    crossing = crossing_frequencies_hz(bridge, walking_sdof(mass, pacing), 2)
    assert crossing[0] < bridge.frequencies_hz[0]
    for n in range(2):
        est = empty_bridge_frequency_hz(
            crossing[n], pedestrian_mass_kg=mass, position_m=0.0, span_m=span,
            bridge_mass_per_length_kgm=mb, mode=n + 1, pedestrian=walking_pedestrian(mass, pacing),
            phi_squared=CROSSING_PHI_SQUARED)
        assert est == pytest.approx(bridge.frequencies_hz[n], rel=1e-4)


def test_prior_estimate_with_everything_given_is_the_exact_correction():
    phi2 = float(np.sin(np.pi * 9.9 / 33.0)) ** 2
    est, sd = prior_empty_bridge_frequency_hz(3.568, modal_mass_kg=0.5 * 224.0 * 33.0,
                                              pedestrian_mass_kg=60.0, phi_squared=phi2)
    assert est == pytest.approx(empty_bridge_frequency_hz(3.568, **PAPER), rel=1e-12)
    assert sd == 0.0
    # one unknown widens it; the exact value stays inside two of its sigmas
    for kw in ({"pedestrian_mass_kg": 60.0}, {"phi_squared": phi2}, {}):
        e, sd = prior_empty_bridge_frequency_hz(3.568, modal_mass_kg=3696.0, **kw)
        assert sd > 0 and abs(e - 3.593) < 2 * sd
    with pytest.raises(InputError, match="modal mass"):
        prior_empty_bridge_frequency_hz(3.568, modal_mass_kg=0.0)
    with pytest.raises(InputError, match="phi squared"):
        person_load_nodes_kg(phi_squared=1.5)


def test_prior_estimate_against_coupled_eigenvalues_of_random_standing_people():
    """People of 45-100 kg standing at 15-42 % of random spans (the validation's draw): their
    coupled f_b1 (eigenvalues of the FE bridge with the standing body attached, model layer),
    corrected with the bridge's modal mass only, lands within 1 % of the empty bridge far more
    often than uncorrected, and the prior's spread is an honest sigma."""
    from pedsense.model import Footbridge, standing_sdof
    from pedsense.model.coupled_modes import coupled_modes

    rng = np.random.default_rng(7)
    raw_ok, est_ok, z = [], [], []
    for _ in range(150):
        span, mb = rng.uniform(15, 50), rng.uniform(150, 600)
        f_target = rng.uniform(1.5, 8.0)
        ei = (f_target * 2 * span**2 / np.pi) ** 2 * mb  # f1 = pi/(2 L^2) sqrt(EI/m)
        bridge = Footbridge(span, ei, mb, 10, 0.0)
        f0 = bridge.frequencies_hz[0]
        s = rng.uniform(0.15, 0.42)
        x = span * (s if rng.random() < 0.5 else 1 - s)
        fc = coupled_modes(bridge, [(standing_sdof(rng.uniform(45, 100)), x)], 1).frequencies_hz[0]
        est, sd = prior_empty_bridge_frequency_hz(fc, modal_mass_kg=0.5 * mb * span)
        raw_ok.append(abs(fc / f0 - 1) <= 0.01)
        est_ok.append(abs(est / f0 - 1) <= 0.01)
        z.append((est - f0) / sd)
    z = np.array(z)
    # measured: 91 % uncorrected, 100 % corrected; |z| <= 2 in 100 %, median z +0.33,
    # std(z) 0.86, |z| < 1 in 65 % (68 % for a unit normal); a sd five times too wide would
    # give std(z) ~0.17 and |z| < 1 in 100 %, one five times too narrow std(z) ~4
    assert np.mean(est_ok) >= 0.98 and np.mean(est_ok) > np.mean(raw_ok) + 0.05
    assert 0.9 <= np.mean(np.abs(z) <= 2.0) and abs(np.median(z)) < 0.6
    assert 0.6 < np.std(z) < 1.3
    assert 0.5 <= np.mean(np.abs(z) < 1.0) <= 0.85


def test_the_load_prior_follows_the_mode_shape():
    # over 15-50 % of the span: mean sin^2 0.68 for mode 1, lower for mode 2 (node at midspan)
    n1 = person_load_nodes_kg(mass_kg=1.0, nodes=64)
    n2 = person_load_nodes_kg(mass_kg=1.0, nodes=64, mode=2)
    assert n1.mean() == pytest.approx(0.68, abs=0.01)
    assert n2.mean() == pytest.approx(0.61, abs=0.01) and n2.min() < 0.01
    with pytest.raises(InputError, match="mode"):
        person_load_nodes_kg(mode=0)
