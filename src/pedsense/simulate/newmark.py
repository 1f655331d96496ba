"""Stability of Newmark-beta on the bridge + pedestrians system (pure numpy).

Newmark's rule with gamma >= 1/2 is unconditionally stable when 2 beta >= gamma (the default
average acceleration, beta = 1/4, gamma = 1/2). With 2 beta < gamma (linear acceleration,
beta = 1/6, or beta = 1/4 with gamma > 1/2) it is stable only while omega dt stays below
Omega_crit = 1 / sqrt(gamma / 2 - beta) for every mode of the system (Hughes, *The Finite
Element Method*, §9.1; undamped, which is the conservative bound). The solver keeps every FE
mode, and the highest one of the paper's 10-element bridge is at 1827 Hz: at beta = 1/6 the step
must then be shorter than 0.30 ms, and at the default 0.5 ms step the response grows without
bound to inf and NaN within a fraction of a second.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from pedsense.model.bridge import Footbridge
from pedsense.model.pedestrians import BiodynamicSDOF


def critical_omega_dt(beta: float, gamma: float) -> float:
    """Largest stable omega dt of Newmark (beta, gamma), ``inf`` when unconditionally stable."""
    if 2.0 * beta >= gamma:
        return math.inf
    return 1.0 / math.sqrt(0.5 * gamma - beta)


def highest_omega_rad_s(bridge: Footbridge, models: Sequence[BiodynamicSDOF | None] = ()) -> float:
    """The highest natural circular frequency of the bridge with ``models`` attached anywhere on
    it (rad/s), bounded from above up to a sampling of the span.

    Each body of mass m and stiffness k adds the rank-1 form k (phi^T eta - z)^2 to the
    stiffness, whose largest eigenvalue against the mass is k (|phi(x)|^2 + 1/m); by Weyl's
    inequality the system's largest omega^2 is at most the bridge's plus the sum of these, with
    |phi(x)|^2 taken at its largest over the span. That largest value is sampled (16 points
    per element), so it can lie a little below the true one between points; the default step,
    90 % of the limit, leaves room for that.
    """
    w2 = float(bridge.modes.omega_rad_s[-1] ** 2)
    bodies = [m for m in models if m is not None]
    if bodies:
        xs = np.linspace(0.0, bridge.length_m, 16 * bridge.elements + 1)
        phi2 = max(float(np.sum(bridge.modal_shape(float(x))[0] ** 2)) for x in xs)
        w2 += sum(m.stiffness_Npm * (phi2 + 1.0 / m.mass_kg) for m in bodies)
    return math.sqrt(w2)


def stable_time_step_s(beta: float, gamma: float, omega_max_rad_s: float) -> float:
    """Longest time step at which Newmark (beta, gamma) is stable up to ``omega_max_rad_s``."""
    return critical_omega_dt(beta, gamma) / omega_max_rad_s


def newmark_instability(
    dt: float, beta: float, gamma: float, omega_max_rad_s: float
) -> str | None:
    """Why a step ``dt`` is unstable (a phrase for an error message), or ``None`` if it is not."""
    limit = stable_time_step_s(beta, gamma, omega_max_rad_s)
    if dt < limit:
        return None
    return (f"Newmark beta = {beta:.4g} with gamma = {gamma:.4g} (2 beta < gamma) is stable only "
            f"for time steps below {limit:.3g} s here (the highest mode of the model is at "
            f"{omega_max_rad_s / (2 * math.pi):.4g} Hz), and the step is {dt:.3g} s")
