"""Ambient excitation and measurement noise (paper §3.2 and Eq. 10)."""

from __future__ import annotations

from numbers import Integral

import numpy as np

from pedsense.errors import InputError


def ambient_forces(
    n_samples: int, n_points: int, force_std_N: float, rng: np.random.Generator
) -> np.ndarray:
    """Independent N(0, sigma^2) forces, one column per loaded point, one row per sample.

    The simulator holds each row over one output sample interval, so the
    realisation does not depend on the integration step.
    """
    for name, v in (("n_samples", n_samples), ("n_points", n_points)):
        if isinstance(v, bool) or not isinstance(v, Integral) or v < 0:
            raise InputError(f"ambient {name} must be a whole number >= 0, got {v!r}")
    if not (np.isfinite(force_std_N) and force_std_N >= 0):
        raise InputError(f"ambient.force_std_N must be >= 0, got {force_std_N}")
    return force_std_N * rng.standard_normal((n_samples, n_points))


def add_measurement_noise(
    signal: np.ndarray, level: float, rng: np.random.Generator
) -> np.ndarray:
    """Eq. (10): s_c = s + E_c N_s sigma_s, with sigma_s the standard deviation of ``signal``."""
    if not (np.isfinite(level) and level >= 0):
        raise InputError(f"noise level must be >= 0 (0.05 = 5 %), got {level}")
    s = np.asarray(signal, dtype=float)
    if level == 0:
        return s.copy()
    return s + level * rng.standard_normal(s.shape) * np.std(s)
