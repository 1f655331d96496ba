"""The footbridge model refuses parameters outside a physical range, with one clear line."""

import math

import numpy as np
import pytest

from pedsense.errors import InputError
from pedsense.model import Footbridge


@pytest.mark.parametrize("kwargs, fragment", [
    ({"mass_per_length_kgm": 1e-300}, "bridge.mass_per_length_kgm = 1e-300 kg/m"),
    ({"mass_per_length_kgm": 1e300}, "bridge.mass_per_length_kgm = 1e+300 kg/m"),
    ({"mass_per_length_kgm": math.nan}, "bridge.mass_per_length_kgm = nan"),
    ({"flexural_rigidity_Nm2": 1e300}, "bridge.flexural_rigidity_Nm2"),
    ({"flexural_rigidity_Nm2": math.inf}, "bridge.flexural_rigidity_Nm2"),
    ({"length_m": 1e-300}, "bridge.length_m"),
    ({"length_m": 1e300}, "bridge.length_m"),
    ({"flexural_rigidity_Nm2": 1.0}, "first natural frequency of 9.64e-05 Hz"),
    ({"elements": 100_000}, "bridge.elements must be an integer from 2 to 400"),
    ({"elements": 401}, "from 2 to 400"),
])
def test_unphysical_bridges_are_refused_before_any_matrix_is_built(kwargs, fragment):
    with pytest.raises(InputError) as exc:
        Footbridge(**kwargs)
    assert fragment in str(exc.value)
    assert "\n" not in str(exc.value)


def test_the_limits_still_admit_real_bridges():
    for b in (Footbridge(), Footbridge(25.0, 3.5e10 * 1.3901, 18358.0, 10),
              Footbridge(elements=400), Footbridge(mass_per_length_kgm=1e6)):
        assert np.all(np.isfinite(b.frequencies_hz)) and b.frequencies_hz[0] > 0


def test_a_failed_eigenproblem_is_an_input_error(monkeypatch):
    import scipy.linalg

    def broken(*_a, **_k):
        raise np.linalg.LinAlgError("The algorithm failed to compute an eigenvalue")

    monkeypatch.setattr(scipy.linalg, "eigh", broken)
    with pytest.raises(InputError, match="no finite, positive natural frequencies"):
        _ = Footbridge().frequencies_hz


def test_non_finite_eigenvalues_are_an_input_error(monkeypatch):
    import scipy.linalg

    monkeypatch.setattr(scipy.linalg, "eigh", lambda k, m: (np.full(k.shape[0], np.nan), np.eye(k.shape[0])))
    with pytest.raises(InputError, match="FE eigenproblem"):
        _ = Footbridge().modes
