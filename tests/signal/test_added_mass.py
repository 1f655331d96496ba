"""Empty-bridge frequency from the coupled one (GUIDE §4 numbers)."""

import numpy as np
import pytest

from pedsense.errors import InputError
from pedsense.signal.added_mass import (
    dynamic_mass_kg,
    empty_bridge_frequency_hz,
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
    with pytest.raises(InputError):
        empty_bridge_frequency_hz(3.5, **dict(PAPER, position_m=40.0))
    with pytest.raises(InputError):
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
