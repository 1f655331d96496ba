"""One-sided likelihood of a crowd mode: walkers read it nearly unbiased, fixed pedestrians low.

Every pedestrian's added mass lowers the frequency their phone feels. A walker's
shift is small (they move through the mode shape and the walking body model,
paper Eq. 3, is light: median -0.1 % on the validation's random bridges, but
-0.2 to -0.35 % below 4 Hz, near the walking body's own resonance at ~2.6 Hz), so a
walker's estimate is modelled as symmetric about mu (1 - beta(f)), with a
Student-t error (``t_dof`` degrees of freedom: interpolated peaks have heavier
tails than a Gaussian) of the peak's stated relative uncertainty s. The expected
shift beta(f) = ``walker_shift_scale_rel`` x Re m_dyn,w(f) / (1.1 m) follows the
walking body's dynamic mass (75 kg at 1.8 Hz pacing): 0.29 % at 2.5 Hz, 0.09 % at
4 Hz, 0.025 % at 6 Hz with the default 0.3 %. That is 60-90 % of the walkers'
measured median coupled shift (-0.34, -0.23, -0.09 % in the 1.5-2.5, 3-4 and 4-5 Hz
bands); the full size (0.5-0.7 %) over-corrected the consensus of cached blind trials
(median f_b1 error +0.05 to +0.08 %, CI coverage 91.5 and 87.5 % against 94 %). A person
standing or jumping at one spot adds phi(x)^2 Re m_dyn, which is positive for
the standing body (paper Eq. 1) at every frequency, so their estimate is

    x = mu (1 - delta) + mu s e,    delta ~ Exponential(mean lambda(f)),  e ~ N(0, 1):

an exponentially modified Gaussian in y = x / mu - 1 (a soft lower bound). The
shift's scale follows the standing body's dynamic mass, lambda(f) =
``shift_scale_rel`` x Re m_dyn(f) / (1.1 M) (1.1-1.25 M below 6 Hz, 0.49 M at
9 Hz, 0.16 M at 15 Hz), floored at 2 % of the low-frequency scale. A fixed
pedestrian's estimate is an outlier (a wrong peak) with probability
``outlier_fraction``, uniform over ``outlier_width_rel``. A sensor that carries no
body (``unloaded``: a phone lying on the deck) reads mu itself, with the walkers'
Student-t error and no shift.

**Known modal mass** (``modal_mass_kg``, e.g. from the bridge's drawings: m_b L / 2 for a
uniform simply supported span). The shifts then follow from the physics instead of a
population scale: a fixed pedestrian's estimate reads mu (1 + n d(f) / M)^(-1/2) with
n = m phi(x)^2 unknown, its prior that of a body of 45-100 kg standing anywhere in 15-50 %
of the span (either half; :data:`pedsense.signal.added_mass.PERSON_MASS_RANGE_KG` and
``PERSON_POSITION_RANGE``) and d(f) = Re m_dyn(f) / m of the standing body (Eq. 1), so its
likelihood is a mixture of Gaussians over ``PERSON_LOAD_NODES`` quantiles of n (one shared
modal mass, each person's own unknown load); a walker reads mu (1 + 0.75 Re m_dyn,w(f) / M)^(-1/2) of the
typical walker (the crossing's phi^2-weighted mean 3/4,
:data:`pedsense.signal.added_mass.CROSSING_PHI_SQUARED`). Everything else is as above.

The mode's frequency is the maximum-likelihood mu; its 95 % interval the
profile-likelihood interval (negative log-likelihood within 1.92 of its minimum).
The stated uncertainties are scaled up where the members scatter more than they
claim (:func:`uncertainty_scale`).
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import brentq, minimize_scalar
from scipy.special import log_ndtr

from pedsense.errors import InputError
from pedsense.signal.added_mass import (
    CROSSING_PHI_SQUARED,
    PERSON_LOAD_NODES,
    dynamic_mass_kg,
    person_load_nodes_kg,
    standing_dynamic_mass_ratio,
    walking_pedestrian,
)

#: Mean relative shift of a fixed pedestrian's estimate at low frequency (exponential scale).
FIXED_SHIFT_SCALE_REL = 0.01
#: Expected relative shift of a walker's estimate, in units of the walking body's
#: Re m_dyn / (1.1 m) (see :func:`walker_shift_rel`).
WALKER_SHIFT_SCALE_REL = 0.003
#: The walker whose body model sets the shift's frequency dependence.
_TYPICAL_WALKER = (75.0, 1.8)  # body mass kg, pacing Hz
#: Degrees of freedom of a walker's Student-t error.
WALKER_T_DOF = 4.0
#: Share of fixed pedestrians' estimates taken as outliers (uniform over the window).
OUTLIER_FRACTION = 0.05
#: Relative width over which an outlier is uniform.
OUTLIER_WIDTH_REL = 0.06
#: Half the 95 % quantile of chi-square with one degree of freedom (profile-likelihood interval).
_HALF_CHI2_95 = 1.920729410347062
_HALF_LOG_2PI = 0.5 * float(np.log(2.0 * np.pi))
#: Below this a mixture sum is recomputed around its largest term (float64 underflow margin).
_TINY = 1e-250
#: Grid points of the global search before the local refinement.
_GRID = 64
#: Members evaluated at once on the grid (bounds the memory of a 100 000-recording mode).
_CHUNK = 16384
#: Standing body's Re m_dyn / M at low frequency (paper Eq. 1): the shift scale's reference.
_LOW_FREQUENCY_DYNAMIC_MASS = 1.1


def _typical_walker_dynamic_mass_kg(frequency_hz: float) -> tuple[float, float]:
    """``(Re m_dyn(f) floored at 0, m)`` of the typical walker's body (paper Eq. 3)."""
    m, c, k = walking_pedestrian(*_TYPICAL_WALKER)
    return max(dynamic_mass_kg(float(frequency_hz), m, c, k).real, 0.0), m


def known_mass_shifts_rel(frequency_hz: float, modal_mass_kg: float,
                          nodes: int = PERSON_LOAD_NODES) -> tuple[np.ndarray, float]:
    """``(fixed, walker)``: relative lowering 1 - f/mu of a mode of modal mass ``modal_mass_kg``
    at ``frequency_hz``; ``fixed`` at each of the :func:`person_load_nodes_kg` (mode 1's shape:
    which mode a cluster is, is not known), ``walker`` for the typical walker (75 kg at 1.8 Hz
    pacing) over a whole crossing."""
    if not (np.isfinite(modal_mass_kg) and modal_mass_kg > 0):
        raise InputError(f"modal mass must be a positive number of kg, got {modal_mass_kg}")
    d = standing_dynamic_mass_ratio(frequency_hz)
    fixed = 1.0 - 1.0 / np.sqrt(1.0 + person_load_nodes_kg(nodes=nodes) * d / modal_mass_kg)
    dw, _ = _typical_walker_dynamic_mass_kg(frequency_hz)
    walker = 1.0 - 1.0 / np.sqrt(1.0 + CROSSING_PHI_SQUARED * dw / modal_mass_kg)
    return fixed, float(walker)


def fixed_shift_scale_rel(frequency_hz: float, scale_rel: float = FIXED_SHIFT_SCALE_REL) -> float:
    """Mean relative added-mass shift of a fixed pedestrian's estimate at ``frequency_hz``."""
    ratio = standing_dynamic_mass_ratio(frequency_hz) / _LOW_FREQUENCY_DYNAMIC_MASS
    return float(scale_rel * max(ratio, 0.02))


def walker_shift_rel(frequency_hz: float, scale_rel: float = WALKER_SHIFT_SCALE_REL) -> float:
    """Expected relative added-mass shift of a walker's estimate at ``frequency_hz``.

    ``scale_rel`` x Re m_dyn(f) / (1.1 m) of the paper's walking body (Eq. 3) of a
    75 kg walker at 1.8 Hz pacing (its own resonance ~2.6 Hz, heavily damped); zero
    where the real part turns negative.
    """
    dw, m = _typical_walker_dynamic_mass_kg(frequency_hz)
    return float(scale_rel * dw / m / _LOW_FREQUENCY_DYNAMIC_MASS)


def _negative_log_likelihood(mu: np.ndarray, f: np.ndarray, s: np.ndarray, walker: np.ndarray,
                             lam: float, t_dof: float, log_eps: float, log_keep: float,
                             beta: float | np.ndarray = 0.0,
                             fixed_shifts: np.ndarray | None = None) -> np.ndarray:
    """Negative log-likelihood at each candidate ``mu`` (constants in mu dropped).

    ``walker``: the members with a symmetric (Student-t) error; ``beta``: their
    expected relative shift (one value, or one per member); ``fixed_shifts``: the
    fixed pedestrians' equally likely relative shifts (known modal mass), replacing
    the exponential of mean ``lam``.
    """
    out = np.zeros(mu.size)
    a = 1.0 / lam
    b_all = np.broadcast_to(np.asarray(beta, float), f.shape)
    for lo in range(0, f.size, _CHUNK):
        sl = slice(lo, lo + _CHUNK)
        y = f[None, sl] / mu[:, None] - 1.0
        w = walker[sl]
        if np.any(w):
            # a walker reads mu lowered by the walking body's expected shift beta
            zw = (y[:, w] + b_all[sl][w]) / s[None, sl][:, w]
            out += 0.5 * (t_dof + 1.0) * np.log1p(zw**2 / t_dof).sum(axis=1)
        if not np.all(w):
            yf, sf = y[:, ~w], s[None, sl][:, ~w]
            if fixed_shifts is None:
                zf = yf / sf
                dens = np.log(a) + a * yf + 0.5 * (a * sf) ** 2 + log_ndtr(-zf - a * sf)
            else:
                # a mixture of Gaussians over the load nodes; a member so far from every node
                # that the plain sum underflows is summed again around its nearest node (so
                # it keeps a finite density, which matters when there is no outlier term)
                inv = 1.0 / sf
                acc = np.zeros(yf.shape)
                for d in fixed_shifts:
                    z = (yf + d) * inv
                    acc += np.exp(-0.5 * z * z)
                log_acc = np.log(np.maximum(acc, _TINY))
                far = acc < _TINY
                if np.any(far):
                    yb, ib = yf[far], np.broadcast_to(inv, yf.shape)[far]
                    z2 = ((yb[None, :] + fixed_shifts[:, None]) * ib[None, :]) ** 2
                    z2min = z2.min(axis=0)
                    log_acc[far] = np.log(np.exp(-0.5 * (z2 - z2min)).sum(axis=0)) - 0.5 * z2min
                dens = log_acc - np.log(fixed_shifts.size) + np.log(inv) - _HALF_LOG_2PI
            out -= np.logaddexp(log_keep + dens, log_eps).sum(axis=1)
    return out


def uncertainty_scale(frequency_hz: np.ndarray, sigma_rel: np.ndarray, walker: np.ndarray,
                      min_walkers: int = 3) -> float:
    """Factor (>= 1) by which the members' scatter exceeds their stated uncertainties.

    The likelihood trusts the stated uncertainties; where the members scatter more
    than they claim, a one-sided term would otherwise read the upper tail as a hard
    bound. Judged on the members with symmetric errors (``walker``: walkers and
    body-free sensors) when at least ``min_walkers`` of them are there, else on
    every member (conservative: the fixed pedestrians' added-mass shifts widen
    their spread too).
    """
    sel = walker if np.count_nonzero(walker) >= min_walkers else np.ones(walker.size, bool)
    if np.count_nonzero(sel) < 3:
        return 1.0
    y = np.log(frequency_hz[sel])
    spread = 1.4826 * float(np.median(np.abs(y - np.median(y))))
    return max(1.0, spread / float(np.median(sigma_rel[sel])))


def one_sided_ml(
    frequency_hz: np.ndarray,
    sigma_rel: np.ndarray,
    walker: np.ndarray,
    *,
    shift_scale_rel: float = FIXED_SHIFT_SCALE_REL,
    walker_shift_scale_rel: float = WALKER_SHIFT_SCALE_REL,
    t_dof: float = WALKER_T_DOF,
    outlier_fraction: float = OUTLIER_FRACTION,
    outlier_width_rel: float = OUTLIER_WIDTH_REL,
    unloaded: np.ndarray | None = None,
    modal_mass_kg: float | None = None,
) -> tuple[float, float, float]:
    """``(mu, ci_low, ci_high)`` of one mode from its members (see the module docstring).

    ``frequency_hz``: the members' estimates; ``sigma_rel``: their relative
    uncertainties (> 0); ``walker``: True for a walker's recording (a gait comb);
    ``unloaded``: True for a sensor without a body (read unbiased; it wins over
    ``walker``); ``modal_mass_kg``: the mode's modal mass, if known (the shifts then
    follow from it, :func:`known_mass_shifts_rel`, and ``shift_scale_rel`` and
    ``walker_shift_scale_rel`` are not used).
    """
    f = np.asarray(frequency_hz, float)
    s = np.asarray(sigma_rel, float)
    walker_in = np.asarray(walker, bool)
    u = np.zeros(f.shape, bool) if unloaded is None else np.asarray(unloaded, bool)
    if (f.ndim != 1 or f.size == 0 or s.shape != f.shape or walker_in.shape != f.shape
            or u.shape != f.shape):
        raise InputError("one_sided_ml needs equal-length 1-D frequencies, sigmas and walker "
                         "(and unloaded) flags")
    # the symmetric members: walkers (shifted by beta) and body-free sensors (not shifted)
    w = walker_in | u
    if not (np.all(np.isfinite(f)) and np.all(f > 0) and np.all(np.isfinite(s)) and np.all(s > 0)):
        raise InputError("one_sided_ml needs finite positive frequencies and uncertainties")
    if not (0.0 <= outlier_fraction < 1.0 and t_dof > 0 and shift_scale_rel > 0
            and outlier_width_rel > 0 and 0.0 <= walker_shift_scale_rel < 0.1):
        raise InputError("one_sided_ml: outlier_fraction must be in [0, 1), t_dof, "
                         "shift_scale_rel and outlier_width_rel positive, "
                         "walker_shift_scale_rel in [0, 0.1)")
    # the symmetric members' scatter calibrates their uncertainties; without enough of them,
    # everyone's scatter calibrates everyone's (the fixed pedestrians' own calibration is
    # confounded with their added-mass shifts) except a body-free sensor's, which keeps its
    # stated uncertainty: that spread is mostly the fixed pedestrians' shifts
    enough = np.count_nonzero(w) >= 3
    kappa = uncertainty_scale(f, s, w)
    s = np.where(w if enough else ~u, kappa * s, s)
    lam = fixed_shift_scale_rel(float(np.median(f)), shift_scale_rel)
    fixed_shifts: np.ndarray | None = None
    if modal_mass_kg is None:
        b_w = walker_shift_rel(float(np.median(f)), walker_shift_scale_rel)
        shift_room = 6.0 * lam  # how far above its estimate a fixed pedestrian's mu may lie
    else:
        fixed_shifts, b_w = known_mass_shifts_rel(float(np.median(f)), float(modal_mass_kg))
        shift_room = float(fixed_shifts.max()) / (1.0 - float(fixed_shifts.max()))
    beta = np.where(u, 0.0, b_w)
    log_eps = float(np.log(outlier_fraction / outlier_width_rel)) if outlier_fraction > 0 else -np.inf
    log_keep = float(np.log1p(-outlier_fraction))

    def nll(mu: np.ndarray) -> np.ndarray:
        return _negative_log_likelihood(np.atleast_1d(mu), f, s, w, lam, t_dof, log_eps, log_keep,
                                        beta, fixed_shifts)

    # the maximum lies between the lowest member and a little above the highest (a fixed
    # pedestrian's estimate is a lower bound, up to several shift scales above it)
    below = min(4.0 * float(np.max(s)), 0.5)
    b_max = float(np.max(beta))
    above = 4.0 * float(np.max(s)) + shift_room + b_max / (1.0 - b_max)
    grid = np.linspace(float(f.min()) * (1.0 - below), float(f.max()) * (1.0 + above), _GRID)
    v = nll(grid)
    i = int(np.argmin(v))
    a_, b_ = grid[max(i - 1, 0)], grid[min(i + 1, grid.size - 1)]
    res = minimize_scalar(lambda x: float(nll(np.array([x]))[0]), bounds=(a_, b_),
                          method="bounded", options={"xatol": 1e-7 * grid[i]})
    mu, vmin = (float(res.x), float(res.fun)) if res.fun <= v[i] else (float(grid[i]), float(v[i]))

    def drop(x: float) -> float:
        return float(nll(np.array([x]))[0]) - vmin - _HALF_CHI2_95

    step = float(grid[1] - grid[0])

    def edge(side: int) -> float:
        # the first grid point on this side of mu past the 1.92 drop (drop(mu) < 0, so
        # [mu, g] brackets a crossing); beyond the grid, step outward geometrically
        beyond = grid < mu if side < 0 else grid > mu
        pts, vals = grid[beyond], v[beyond]
        if side < 0:
            pts, vals = pts[::-1], vals[::-1]
        over = np.flatnonzero(vals - vmin > _HALF_CHI2_95)
        if over.size:
            g = float(pts[over[0]])
        else:
            g = float(pts[-1]) if pts.size else mu
            cap = 4.0 * float(f.max())  # an interval wider than that says nothing anyway
            for k in range(40):
                nxt = g + side * step * 2.0**k
                if nxt <= 0.0 or nxt >= cap:
                    return g if nxt <= 0.0 else cap
                g = nxt
                if drop(g) > 0.0:
                    break
            else:
                return g
        return float(brentq(drop, g, mu) if side < 0 else brentq(drop, mu, g))

    return mu, min(edge(-1), mu), max(edge(+1), mu)
