"""Empty-bridge frequency from the coupled one, when the pedestrian's mass and position are known.

A pedestrian standing at x on mode n (mode shape phi_n(x) = sin(n pi x / L),
modal mass M_n = m_b L / 2 for a uniform simply supported beam) is a
spring-damper-mass (m, c, k). Eliminating the pedestrian from the two
equations of motion at the coupled angular frequency w gives exactly

    w0^2 = w^2 (1 + phi^2 m_dyn(w) / M_n),   m_dyn(w) = m (k + i w c) / (k + i w c - w^2 m),

where w0 is the empty-bridge angular frequency. The real part of the complex
dynamic mass is used (the pedestrian's damping mostly adds modal damping).
Below the pedestrian's resonance m_dyn > m: a 61.8 kg standing body at 3.6 Hz
weighs in as ~75 kg (damped) or ~100 kg (undamped). A rigid added mass
(``m_dyn = m``) is the limit k -> infinity.

A walker moves over the whole span; the phone sees each position in
proportion to the mode's energy there, so phi^2 is replaced by its
phi^2-weighted crossing mean, 3/4 (:data:`CROSSING_PHI_SQUARED`), with the
paper's walking body model (Eq. 3) at the pacing rate.

Check (GUIDE.md §4): 60 kg standing at 9.9 m on the paper's bridge,
coupled 3.568 Hz (damped) -> 3.592 Hz, 3.560 Hz (undamped) -> 3.591 Hz;
empty-bridge value 3.593 Hz.
"""

from __future__ import annotations

import numpy as np

from pedsense.errors import InputError
from pedsense.model.bridge import uniform_modal_mass_kg
from pedsense.model.pedestrians import standing_coefficients, walking_coefficients

#: A walker over a whole crossing: phi_n^2 averaged with weight phi_n^2 (the mode's energy
#: at the walker's position), int sin^4 / int sin^2 = 3/4 for every mode n.
CROSSING_PHI_SQUARED = 0.75

def standing_pedestrian(mass_kg: float) -> tuple[float, float, float]:
    """(m, c, k) of the paper's standing/jumping biodynamic model (Eq. 1,
    :func:`pedsense.model.pedestrians.standing_coefficients`) for body mass ``mass_kg``; any
    positive mass (an estimate need not lie in the simulator's range)."""
    if not mass_kg > 0:
        raise InputError(f"pedestrian mass must be positive, got {mass_kg}")
    return standing_coefficients(mass_kg)


def walking_pedestrian(mass_kg: float, pacing_hz: float) -> tuple[float, float, float]:
    """(m, c, k) of the paper's walking biodynamic model (Eq. 3,
    :func:`pedsense.model.pedestrians.walking_coefficients`); any positive mass and any
    pacing rate at which Eq. 3 gives a positive mass (an identified pacing rate need not lie
    in the simulator's range)."""
    if not mass_kg > 0:
        raise InputError(f"pedestrian mass must be positive, got {mass_kg}")
    return walking_coefficients(mass_kg, pacing_hz)


#: Body mass assumed for a pedestrian's transmissibility when none is given (the
#: walking model depends on it only weakly: the log-log slope of |H|^2 above 4 Hz is
#: -2.3 ... -2.6 for 45-100 kg at 1.6-2.0 Hz pacing; the standing model not at all).
TYPICAL_BODY_MASS_KG = 75.0


def natural_frequency_hz(m: float, k: float) -> float:
    """Undamped natural frequency sqrt(k/m) / (2 pi) of a spring-mass body on a rigid base."""
    return float(np.sqrt(k / m) / (2.0 * np.pi))


def transmissibility(frequency_hz, m: float, c: float, k: float):
    """``H = (k + i w c) / (k - w^2 m + i w c)``: body motion over base motion (array or scalar)."""
    w = 2.0 * np.pi * np.asarray(frequency_hz, dtype=float)
    z = k + 1j * w * c
    return z / (z - w * w * m)


def body_power_gain(m: float, c: float, k: float):
    """|H(f)|^2 of a base-driven spring-damper-mass (:func:`transmissibility`), as a function.

    The phone on a pedestrian records the body, which the bridge drives through
    this transmissibility. Returns a function of a frequency array (Hz).
    """
    return lambda f_hz: np.abs(transmissibility(f_hz, m, c, k)) ** 2


def dynamic_mass_kg(frequency_hz: float, m: float, c: float, k: float) -> complex:
    """Complex dynamic mass of a base-driven spring-damper-mass at ``frequency_hz``: m H."""
    return complex(m * transmissibility(frequency_hz, m, c, k))


def empty_bridge_frequency_hz(
    coupled_hz: float,
    *,
    pedestrian_mass_kg: float,
    position_m: float,
    span_m: float,
    bridge_mass_per_length_kgm: float,
    mode: int = 1,
    pedestrian: tuple[float, float, float] | None = None,
    phi_squared: float | None = None,
) -> float:
    """Estimated frequency of mode ``mode`` of the bridge without the pedestrian.

    Parameters
    ----------
    coupled_hz
        The frequency identified with the pedestrian on the bridge.
    pedestrian_mass_kg, position_m
        Body mass and (fixed) position from the left support.
    span_m, bridge_mass_per_length_kgm
        Give the mode shape sin(n pi x/L) and modal mass m_b L / 2.
    pedestrian
        (m, c, k) of the biodynamic model; default the paper's standing model
        (Eq. 1) for ``pedestrian_mass_kg``. ``(m, 0, inf)`` is a rigid mass.
    phi_squared
        Use this squared mode-shape value instead of sin^2(n pi x / L), e.g.
        :data:`CROSSING_PHI_SQUARED` for a walker over a whole crossing
        (``position_m`` is then only range-checked).
    """
    if not (span_m > 0 and bridge_mass_per_length_kgm > 0):
        raise InputError("span and bridge mass per length must be positive")
    if not 0.0 <= position_m <= span_m:
        raise InputError(f"position {position_m} m is off the {span_m} m span")
    if mode < 1:
        raise InputError(f"mode number must be >= 1, got {mode}")
    m, c, k = pedestrian if pedestrian is not None else standing_pedestrian(pedestrian_mass_kg)
    phi2 = (float(np.sin(mode * np.pi * position_m / span_m)) ** 2 if phi_squared is None
            else float(phi_squared))
    modal_mass = uniform_modal_mass_kg(bridge_mass_per_length_kgm, span_m)
    m_dyn = m if not np.isfinite(k) else dynamic_mass_kg(coupled_hz, m, c, k).real
    ratio = 1.0 + phi2 * m_dyn / modal_mass
    if ratio <= 0:
        raise InputError("added-mass correction undefined (pedestrian resonance dominates)")
    return float(coupled_hz * np.sqrt(ratio))


#: A person standing or jumping whose mass or position is not given: prior body mass
#: (uniform, kg) ...
PERSON_MASS_RANGE_KG = (45.0, 100.0)
#: ... and prior position (uniform, fraction of the span from the nearer support: away
#: from the supports, either half).
PERSON_POSITION_RANGE = (0.15, 0.5)
#: Quantiles of the prior load m phi^2 used in its place.
PERSON_LOAD_NODES = 8
_PRIOR_GRID = 64


def standing_dynamic_mass_ratio(frequency_hz: float) -> float:
    """Re m_dyn(f) / M of the paper's standing body (Eq. 1) per kg of body mass, floored at 0
    (1.04 at 0.5 Hz, 1.22 at 3 Hz, 1.24 at 4 Hz, 0.98 at 6 Hz, 0.49 at 9 Hz, 0.16 at 15 Hz)."""
    m, c, k = standing_pedestrian(1.0)
    return max(dynamic_mass_kg(float(frequency_hz), m, c, k).real, 0.0)


def person_load_nodes_kg(mass_kg: float | None = None, phi_squared: float | None = None,
                         nodes: int = PERSON_LOAD_NODES, mode: int = 1) -> np.ndarray:
    """Quantile midpoints (kg) of a fixed pedestrian's load n = m phi^2 on mode ``mode``.

    What is not given comes from the prior: body mass uniform over
    :data:`PERSON_MASS_RANGE_KG`, position uniform over :data:`PERSON_POSITION_RANGE` of the
    span with phi = sin(mode pi x / L). Deterministic (a 64-point midpoint grid per unknown).
    """
    if nodes < 1 or mode < 1:
        raise InputError(f"nodes and mode must be at least 1, got {nodes} and {mode}")
    q = (np.arange(_PRIOR_GRID) + 0.5) / _PRIOR_GRID
    if mass_kg is None:
        m = PERSON_MASS_RANGE_KG[0] + (PERSON_MASS_RANGE_KG[1] - PERSON_MASS_RANGE_KG[0]) * q
    else:
        if not (np.isfinite(mass_kg) and mass_kg > 0):
            raise InputError(f"pedestrian mass must be positive, got {mass_kg}")
        m = np.array([float(mass_kg)])
    if phi_squared is None:
        x = PERSON_POSITION_RANGE[0] + (PERSON_POSITION_RANGE[1] - PERSON_POSITION_RANGE[0]) * q
        p2 = np.sin(mode * np.pi * x) ** 2
    else:
        if not (np.isfinite(phi_squared) and 0.0 <= phi_squared <= 1.0):
            raise InputError(f"phi squared must lie in [0, 1], got {phi_squared}")
        p2 = np.array([float(phi_squared)])
    load = np.sort((m[:, None] * p2[None, :]).ravel())
    return np.quantile(load, (np.arange(nodes) + 0.5) / nodes)


def prior_empty_bridge_frequency_hz(
    coupled_hz: float,
    *,
    modal_mass_kg: float,
    pedestrian_mass_kg: float | None = None,
    phi_squared: float | None = None,
    mode: int = 1,
) -> tuple[float, float]:
    """``(estimate, sd)`` of the empty-bridge frequency under a standing or jumping person
    whose mass or position is unknown (:func:`person_load_nodes_kg` on mode ``mode``): the mean and the
    standard deviation of coupled_hz sqrt(1 + n Re m_dyn(f)/(m M)) over the prior's load
    nodes n, with the paper's standing body (Eq. 1). ``sd`` is the prior's share of the
    uncertainty only (add the measurement's in quadrature)."""
    if not (np.isfinite(modal_mass_kg) and modal_mass_kg > 0):
        raise InputError(f"modal mass must be a positive number of kg, got {modal_mass_kg}")
    d = standing_dynamic_mass_ratio(coupled_hz)
    f0 = float(coupled_hz) * np.sqrt(
        1.0 + person_load_nodes_kg(pedestrian_mass_kg, phi_squared, mode=mode) * d / modal_mass_kg)
    return float(f0.mean()), float(f0.std())
