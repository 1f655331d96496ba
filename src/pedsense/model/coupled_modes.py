"""Natural frequencies of the bridge with pedestrians attached at fixed points.

A standing (or jumping, between jumps) pedestrian adds mass, stiffness and a
lot of damping at its position and so shifts the bridge frequencies a phone
measures. This solves the coupled eigenproblem in the bridge's full modal basis.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from numbers import Integral

import numpy as np
import scipy.linalg

from pedsense.errors import InputError
from pedsense.model.bridge import Footbridge
from pedsense.model.pedestrians import BiodynamicSDOF


@dataclass(frozen=True)
class CoupledModes:
    """Bridge-dominated modes of the coupled bridge + pedestrians system, ascending.

    ``frequencies_hz``: damped natural frequencies |Im(lambda)| / (2 pi), Hz, what a record of
    the coupled system shows; ``undamped_frequencies_hz``: the same system with every damper
    removed, Hz; ``damping_ratios``: -Re(lambda) / |lambda| of each mode (a fraction, not %).
    """

    frequencies_hz: np.ndarray  # damped, |Im(lambda)| / 2 pi
    undamped_frequencies_hz: np.ndarray  # same system with every damper removed
    damping_ratios: np.ndarray  # -Re(lambda) / |lambda|


def _system(
    bridge: Footbridge, attached: Sequence[tuple[BiodynamicSDOF, float]], damped: bool
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    w = bridge.modes.omega_rad_s
    nm, npd = w.size, len(attached)
    n = nm + npd
    m = np.ones(n)
    k = np.zeros((n, n))
    c = np.zeros((n, n))
    k[:nm, :nm] = np.diag(w**2)
    if damped:
        a0, b0 = bridge.rayleigh_coefficients
        c[:nm, :nm] = np.diag(a0 + b0 * w**2)
    for i, (p, x) in enumerate(attached):
        phi, _ = bridge.modal_shape(x)
        j = nm + i
        m[j] = p.mass_kg
        for mat, coef in ((k, p.stiffness_Npm), (c, p.damping_Nspm if damped else 0.0)):
            mat[:nm, :nm] += coef * np.outer(phi, phi)
            mat[:nm, j] -= coef * phi
            mat[j, :nm] -= coef * phi
            mat[j, j] += coef
    return m, c, k


def coupled_modes(
    bridge: Footbridge,
    attached: Sequence[tuple[BiodynamicSDOF, float]],
    n_modes: int = 3,
) -> CoupledModes:
    """The first ``n_modes`` bridge-dominated modes with pedestrians ``(model, x_m)`` attached.

    ``n_modes`` runs from 1 to the bridge's number of FE modes (2 per element); an
    :class:`InputError` otherwise, as for a position off the span.
    """
    nm = bridge.modes.omega_rad_s.size
    if isinstance(n_modes, bool) or not isinstance(n_modes, Integral) or not 1 <= n_modes <= nm:
        raise InputError(f"n_modes must be an integer from 1 to {nm} (the FE modes of "
                         f"{bridge.elements} elements), got {n_modes!r}")
    m, c, k = _system(bridge, attached, damped=True)
    n = m.size
    a = np.zeros((2 * n, 2 * n))
    a[:n, n:] = np.eye(n)
    a[n:, :n] = -k / m[:, None]
    a[n:, n:] = -c / m[:, None]
    lam, vec = scipy.linalg.eig(a)
    keep = lam.imag > 1e-9
    lam, vec = lam[keep], vec[:n, keep]
    energy = np.abs(vec) ** 2 * m[:, None]
    bridge_share = energy[:nm].sum(axis=0) / energy.sum(axis=0)
    sel = bridge_share > 0.5
    lam = lam[sel]
    order = np.argsort(lam.imag)[:n_modes]
    lam = lam[order]

    mu, _, ku = _system(bridge, attached, damped=False)
    w2, vu = scipy.linalg.eigh(ku, np.diag(mu))
    eu = vu**2 * mu[:, None]
    share_u = eu[:nm].sum(axis=0) / eu.sum(axis=0)
    wu = np.sqrt(np.clip(w2[share_u > 0.5], 0, None))[:n_modes]
    return CoupledModes(
        frequencies_hz=lam.imag / (2 * np.pi),
        undamped_frequencies_hz=wu / (2 * np.pi),
        damping_ratios=-lam.real / np.abs(lam),
    )


def crossing_frequencies_hz(
    bridge: Footbridge,
    pedestrian: BiodynamicSDOF,
    n_modes: int = 3,
    n_points: int = 65,
) -> np.ndarray:
    """Coupled frequencies of a walker averaged over its crossing, mode n weighted by phi_n(x)^2.

    A moving pedestrian has no single coupled frequency; this is what the phone
    sees on average: each position contributes in proportion to the mode's
    energy there. Positions are ``n_points`` evenly spaced from 0.5 m inside
    either support.
    """
    if isinstance(n_points, bool) or not isinstance(n_points, Integral) or n_points < 2:
        raise InputError(f"n_points must be an integer >= 2, got {n_points!r}")
    span = bridge.length_m
    xs = np.linspace(min(0.5, 0.25 * span), span - min(0.5, 0.25 * span), int(n_points))
    f = np.array([coupled_modes(bridge, [(pedestrian, float(x))], n_modes).frequencies_hz
                  for x in xs])
    out = np.empty(f.shape[1])
    for n in range(f.shape[1]):
        w = np.sin((n + 1) * np.pi * xs / span) ** 2
        out[n] = float((f[:, n] * w).sum() / w.sum())
    return out
