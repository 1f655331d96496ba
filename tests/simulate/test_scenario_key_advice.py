"""A mistyped scenario key gets the nearest valid key of its table, or the valid keys."""

import pytest

from pedsense.errors import InputError
from pedsense.simulate import Scenario


@pytest.mark.parametrize("d, message", [
    ({"pedestrians": [{"activity": "walking", "mass": 70}]},
     "pedestrians[0].mass: unknown key; did you mean mass_kg?"),
    ({"pedestrians": [{"activity": "standing", "positon_m": 3}]},
     "pedestrians[0].positon_m: unknown key; did you mean position_m?"),
    ({"bridge": {"lenght_m": 30}}, "bridge.lenght_m: unknown key; did you mean length_m?"),
    ({"simulation": {"sample_rate": 200}},
     "simulation.sample_rate: unknown key; did you mean sample_rate_hz?"),
    ({"noize": {"level": 0.02}}, "noize: unknown key; did you mean noise?"),
])
def test_nearest_key_suggested(d, message):
    with pytest.raises(InputError) as exc:
        Scenario.from_dict(d)
    assert str(exc.value) == f"scenario: {message}"


def test_no_near_key_lists_the_valid_ones():
    with pytest.raises(InputError, match=r"bridge\.zzz: unknown key \(valid: damping_ratio, "
                       r"element_stiffness_factors, elements, flexural_rigidity_Nm2, length_m, "
                       r"mass_per_length_kgm\)$"):
        Scenario.from_dict({"bridge": {"zzz": 1}})
