"""Biodynamic pedestrian models and their forces (paper §2.1).

* Standing (and jumping, which stands between jumps): SDOF of Eq. (1).
* Walking / running: SDOF of Eq. (3), walking force of Eq. (4), gaits of Table 2.
* Jumping force: two Gaussians per cycle, Eq. (2) with Table 1.

All forces are in newtons, positive downward (onto the bridge).
"""

from __future__ import annotations

from dataclasses import dataclass
from numbers import Integral, Real

import numpy as np

from pedsense.errors import InputError
from pedsense.model.limits import PEDESTRIAN_MASS_RANGE_KG

G = 9.81  # m/s^2, the paper's gravitational acceleration


@dataclass(frozen=True)
class BiodynamicSDOF:
    """A damped spring-mass pedestrian: m z'' + c (z' - u_c') + k (z - u_c) = 0.

    ``mass_kg`` (kg, the model's vibrating mass m, not the body mass M it was derived from),
    ``damping_Nspm`` (c, N s/m) and ``stiffness_Npm`` (k, N/m); :func:`standing_sdof` and
    :func:`walking_sdof` give the paper's (Eqs. 1 and 3).
    """

    mass_kg: float
    damping_Nspm: float
    stiffness_Npm: float

    def __post_init__(self) -> None:
        values = (self.mass_kg, self.damping_Nspm, self.stiffness_Npm)
        if not (all(isinstance(v, Real) and not isinstance(v, bool) for v in values)
                and np.all(np.isfinite(values))
                and self.mass_kg > 0 and self.stiffness_Npm > 0 and self.damping_Nspm >= 0):
            raise InputError(
                "pedestrian model needs mass > 0, stiffness > 0 and damping >= 0; got "
                f"m={self.mass_kg}, c={self.damping_Nspm}, k={self.stiffness_Npm}"
            )

    @property
    def frequency_hz(self) -> float:
        """Undamped natural frequency sqrt(k/m) / (2 pi) on a rigid surface."""
        return float(np.sqrt(self.stiffness_Npm / self.mass_kg) / (2 * np.pi))

    @property
    def damping_ratio(self) -> float:
        """Viscous damping ratio c / (2 sqrt(k m)) on a rigid surface (0.69 for Eq. 1's body)."""
        return float(self.damping_Nspm / (2 * np.sqrt(self.stiffness_Npm * self.mass_kg)))


def _check_mass(mass_kg: float) -> None:
    lo, hi = PEDESTRIAN_MASS_RANGE_KG
    if not (isinstance(mass_kg, Real) and not isinstance(mass_kg, bool)
            and np.isfinite(mass_kg) and lo <= mass_kg <= hi):
        raise InputError(f"pedestrian mass_kg must be between {lo:g} and {hi:g} kg, got {mass_kg}")


def standing_coefficients(mass_kg: float) -> tuple[float, float, float]:
    """Eq. (1)'s (m, c, k): m = 1.03 M, c = 51.6 M, k = 1340 M (M the static body mass), with
    no range check on M (:func:`standing_sdof` checks it)."""
    return 1.03 * mass_kg, 51.6 * mass_kg, 1340.0 * mass_kg


def walking_coefficients(mass_kg: float, pacing_hz: float) -> tuple[float, float, float]:
    """Eq. (3)'s (m, c, k) for body mass ``mass_kg`` at ``pacing_hz``, with no range check on
    either (:func:`walking_sdof` checks them); a non-positive m or k raises
    :class:`InputError`."""
    m = 97.082 + 0.275 * mass_kg - 37.518 * pacing_hz
    if m <= 0:
        raise InputError(
            f"Eq. (3) gives a non-positive walking mass ({m:.1f} kg) for {mass_kg} kg at {pacing_hz} Hz"
        )
    c = 29.041 * m**0.883
    k = 30351.744 - 50.261 * c + 0.035 * c**2
    if k <= 0:
        raise InputError(f"Eq. (3) gives a non-positive stiffness for {mass_kg} kg at {pacing_hz} Hz")
    return m, c, k


def standing_sdof(mass_kg: float) -> BiodynamicSDOF:
    """Eq. (1): m = 1.03 M, k = 1340 M, c = 51.6 M (M the static body mass)."""
    _check_mass(mass_kg)
    return BiodynamicSDOF(*standing_coefficients(mass_kg))


def walking_sdof(mass_kg: float, pacing_hz: float) -> BiodynamicSDOF:
    """Eq. (3): the walking/running SDOF as a function of body mass and pacing rate."""
    _check_mass(mass_kg)
    check_pacing(pacing_hz)
    return BiodynamicSDOF(*walking_coefficients(mass_kg, pacing_hz))


@dataclass(frozen=True)
class Gait:
    """Pacing frequency and forward speed of a walking/running pedestrian (Table 2)."""

    pacing_hz: float
    speed_mps: float


GAITS: dict[str, Gait] = {
    "slow": Gait(1.7, 1.1),
    "normal": Gait(2.0, 1.5),
    "fast": Gait(2.3, 2.2),
    "jog": Gait(2.5, 3.3),
}

# Eq. (4) with [42]: (alpha_i, phi_i) of the first three harmonics
WALKING_HARMONICS: tuple[tuple[float, float], ...] = ((0.4, 0.0), (0.1, np.pi / 2), (0.1, np.pi / 2))


#: Pacing rates of Eq. (3) and (4) (Hz): slow walking to running.
PACING_RANGE_HZ = (1.0, 3.5)


def check_pacing(pacing_hz: float) -> None:
    lo, hi = PACING_RANGE_HZ
    if not (isinstance(pacing_hz, Real) and not isinstance(pacing_hz, bool)
            and np.isfinite(pacing_hz) and lo <= pacing_hz <= hi):
        raise InputError(f"pacing_hz must be between {lo} and {hi} Hz, got {pacing_hz}")


def walking_force(
    t_s: np.ndarray,
    mass_kg: float,
    pacing_hz: float,
    harmonics: tuple[tuple[float, float], ...] = WALKING_HARMONICS,
) -> np.ndarray:
    """Eq. (4): F = M g + sum_i M g alpha_i sin(2 pi i f_p t - phi_i).

    ``mass_kg`` and ``pacing_hz`` must lie in the models' ranges (:class:`InputError`
    otherwise), each harmonic's ``(alpha_i, phi_i)`` be finite.
    """
    _check_mass(mass_kg)
    check_pacing(pacing_hz)
    if not all(len(h) == 2 and np.all(np.isfinite(h)) for h in harmonics):
        raise InputError(f"walking force harmonics must be finite (alpha_i, phi_i) pairs, "
                         f"got {list(harmonics)}")
    t = np.asarray(t_s, dtype=float)
    w = mass_kg * G
    f = np.full_like(t, w)
    for i, (alpha, phase) in enumerate(harmonics, start=1):
        f += w * alpha * np.sin(2 * np.pi * i * pacing_hz * t - phase)
    return f


# Table 1: (alpha_i, b_i [s], t_i [s]) of the two Gaussian peaks
JUMP_PEAKS: tuple[tuple[float, float, float], ...] = ((2.795, 0.07, 0.232), (1.4588, 0.06, 0.306))
JUMP_CYCLE_S = 0.5  # the paper applies one jump over 0-0.5 s
#: Jumping rates (Hz): one Eq. (2) cycle lasts :data:`JUMP_CYCLE_S`, so at most 2 Hz.
JUMPING_RANGE_HZ = (0.2, 1.0 / JUMP_CYCLE_S)


def jumping_cycle_force(tau_s: np.ndarray, mass_kg: float) -> np.ndarray:
    """Eq. (2) within one jumping cycle, ``tau_s`` measured from the cycle's start."""
    tau = np.asarray(tau_s, dtype=float)
    f = np.zeros_like(tau)
    for alpha, b, tc in JUMP_PEAKS:
        f += alpha * mass_kg * G * np.exp(-((tau - tc) ** 2) / (2 * b**2))
    return f


def jumping_force(
    t_s: np.ndarray,
    mass_kg: float,
    start_s: float = 0.0,
    jumps: int = 1,
    jumping_hz: float = 1.0 / JUMP_CYCLE_S,
) -> np.ndarray:
    """Jump force: ``jumps`` cycles of Eq. (2) at ``jumping_hz`` from ``start_s``, zero otherwise.

    The default is the paper's single jump over 0-0.5 s; afterwards the
    pedestrian stands (the standing SDOF stays attached throughout).
    """
    _check_mass(mass_kg)
    if isinstance(jumps, bool) or not isinstance(jumps, Integral) or jumps < 0:
        raise InputError(f"jumps must be a whole number >= 0, got {jumps!r}")
    if not (isinstance(start_s, Real) and np.isfinite(start_s)):
        raise InputError(f"jump start_s must be a finite time in seconds, got {start_s!r}")
    lo, hi = JUMPING_RANGE_HZ
    if not (lo <= jumping_hz <= hi + 1e-12):
        raise InputError(
            f"jumping_hz must be between {lo:g} and {hi:g} Hz "
            f"(one Eq. (2) cycle lasts {JUMP_CYCLE_S} s), got {jumping_hz}"
        )
    t = np.asarray(t_s, dtype=float)
    period = 1.0 / jumping_hz
    rel = t - start_s
    k = np.floor(rel / period)
    tau = rel - k * period
    active = (rel >= 0) & (k < jumps) & (tau < JUMP_CYCLE_S)
    f = np.zeros_like(t)
    f[active] = jumping_cycle_force(tau[active], mass_kg)
    return f
