"""Sub-bin peak location: a parabola through the log-amplitude of three bins, with an uncertainty.

For a Hann-windowed sinusoid the log-parabola's bias is at most 0.016 bin
(measured over the whole bin; it is zero at bin centres and half-bins). It stays
robust when the moving sensor's envelope acts as a second window, where
window-exact formulas (Grandke, Jacobsen) lose accuracy (GUIDE.md §6).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numba import njit

from pedsense.signal.types import Spectrum

#: Largest bias of the log-parabola on a Hann-windowed pure tone, in bins.
HANN_LOG_PARABOLA_BIAS_BINS = 0.016
#: Power-weighted frequency spread (in bins, over +-5 bins) of a Hann-windowed pure tone.
HANN_TONE_SPREAD_BINS = 0.5776
#: Error (sigma, bins) per bin of excess spread: calibrated on 60 ambient-excited standing
#: records of the paper's scenario (median |error| 0.27 bin at median excess spread 0.95 bin).
CLUSTER_SIGMA_PER_EXCESS_BIN = 0.42
#: A split fit's (``fit_mode(split_hz=...)``) uncertainty, in variance floors: sqrt(2) because its
#: two humps are the same response's ordinates counted twice, times 1.4 for the single-mode fit's
#: excess over the floor (1.1-1.5x measured on fixed sensors). Measured on 98 hump pairs of dev
#: validation walks (seeds 1, 11, 5, 6, 21): median |error| / u 0.72 (0.674 is calibrated),
#: 87 % within +-1.96 u (with a factor 1: 74 %); held out (2026, 4242): 0.80 and 90 %.
SPLIT_FIT_UNCERTAINTY_FACTOR = 2.0
#: A single-mode fit sees only its window, +-max(15 bins, 8 % of f): for a damped mode that
#: is a few half-bandwidths g, and the frequency's scatter exceeds the variance floor (which
#: assumes the whole response). The Fisher information of the fit's own model over such a
#: window gives these factors over the floor, at window half-widths of W/g half-bandwidths
#: (docs/identification.md, "How honest is the uncertainty"); interpolated in log-log of the
#: excess over 1; held below 2 half-bandwidths, and falling as 1/h beyond 27.
FIT_WINDOW_FACTORS: tuple[tuple[float, float], ...] = ((2.0, 2.3), (4.0, 1.42), (8.0, 1.17),
                                                       (27.0, 1.04))


def fit_window_factor(half_bandwidths: float) -> float:
    """:data:`FIT_WINDOW_FACTORS` at a window half-width of ``half_bandwidths`` (W/g)."""
    h, k = np.log([r[0] for r in FIT_WINDOW_FACTORS]), [r[1] for r in FIT_WINDOW_FACTORS]
    if not half_bandwidths > 0:
        return k[0]
    if half_bandwidths > FIT_WINDOW_FACTORS[-1][0]:
        return 1.0 + (k[-1] - 1.0) * FIT_WINDOW_FACTORS[-1][0] / half_bandwidths
    return float(1.0 + np.exp(np.interp(np.log(half_bandwidths), h, np.log(np.subtract(k, 1.0)))))


#: Rayleigh median: the running-median floor of noise-only amplitude is sigma * sqrt(2 ln 2).
_RAYLEIGH_MEDIAN = float(np.sqrt(2.0 * np.log(2.0)))


@dataclass(frozen=True)
class SubBin:
    """Result of :func:`log_parabola`: frequency, amplitude, one-sigma uncertainty, offset in bins."""

    frequency_hz: float
    amplitude: float
    uncertainty_hz: float
    offset_bins: float


def excess_spread_bins(spec: Spectrum, index: int, half_width_bins: int = 5) -> float:
    """Power-weighted spread of the spectrum around ``index`` beyond that of a pure Hann tone, in bins.

    A lightly damped mode under random excitation is a cluster of ripples, not a
    clean main lobe; its excess spread measures how much the ripples can move the
    maximum (zero for a stationary sinusoid).
    """
    return float(excess_spread_bins_many(spec, np.array([int(index)]), half_width_bins)[0])


def excess_spread_bins_many(spec: Spectrum, indices: np.ndarray,
                            half_width_bins: int = 5) -> np.ndarray:
    """:func:`excess_spread_bins` at each of ``indices`` (one array operation for the bins whose
    window lies inside the spectrum, a loop for the few at its ends)."""
    k = np.asarray(indices, dtype=np.intp)
    w_all = spec.amplitude ** (2 if spec.kind == "amplitude" else 1)
    n, h = w_all.size, int(half_width_bins)
    out = np.empty(k.size)
    inner = (k - h >= 0) & (k + h + 1 <= n)
    if inner.any():
        ki = k[inner]
        w = np.lib.stride_tricks.sliding_window_view(w_all, 2 * h + 1)[ki - h]
        idx = (ki - h)[:, None] + np.arange(2 * h + 1, dtype=float)
        out[inner] = _spread(w, idx)
    for j in np.flatnonzero(~inner):
        lo, hi = max(k[j] - h, 0), min(k[j] + h + 1, n)
        out[j] = _spread(w_all[lo:hi][None, :], np.arange(lo, hi, dtype=float)[None, :])[0]
    return out


def _spread(w: np.ndarray, idx: np.ndarray) -> np.ndarray:
    """Excess spread (bins) of each row of weights ``w`` at bin numbers ``idx``."""
    tot = np.sum(w, axis=1)
    out = np.zeros(w.shape[0])
    ok = tot > 0
    if ok.any():
        w, idx, tot = w[ok], idx[ok], tot[ok]
        mu = np.sum(w * idx, axis=1) / tot
        var = np.sum(w * (idx - mu[:, None]) ** 2, axis=1) / tot
        out[ok] = np.sqrt(np.maximum(var - HANN_TONE_SPREAD_BINS**2, 0.0))
    return out


def log_parabola(
    spec: Spectrum, index: int, floor: np.ndarray | None = None
) -> SubBin:
    """Interpolate the peak at bin ``index`` of ``spec`` with a parabola on ln(amplitude).

    ``p = (a - c) / (2 (a - 2b + c))`` with ``a, b, c`` the log amplitudes at
    ``index - 1, index, index + 1``, clipped to [-0.5, 0.5] bin.

    The uncertainty (one sigma) combines the bias bound of the method with the
    propagation of additive noise: each bin's log amplitude is perturbed by about
    ``1 / (1.18 * SNR_k)`` where ``SNR_k`` is its amplitude over the noise
    ``floor`` (the running median, a Rayleigh median), and a cluster term
    ``0.42 * excess_spread_bins`` for peaks wider than a Hann tone (random
    response of a lightly damped mode; calibrated, see docs/identification.md).
    Without ``floor`` the noise term is left out. For a PSD, log(PSD) = 2 log(amplitude) gives the same
    vertex; the noise term is halved accordingly.
    """
    f, a, u, p = log_parabola_many(spec, np.array([int(index)]), floor)
    return SubBin(float(f[0]), float(a[0]), float(u[0]), float(p[0]))


def log_parabola_many(
    spec: Spectrum, indices: np.ndarray, floor: np.ndarray | None = None
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """:func:`log_parabola` at each of ``indices`` as arrays: frequency (Hz), amplitude,
    uncertainty (Hz) and offset (bins). One array operation: :func:`pedsense.signal.peaks.find_peaks`
    interpolates every peak of a spectrum at once."""
    a_all = spec.amplitude
    df = spec.bin_spacing_hz
    k = np.asarray(indices, dtype=np.intp)
    freq = np.asarray(spec.frequency_hz[k], dtype=float).copy()
    amp = np.asarray(a_all[k], dtype=float).copy()
    unc = np.full(k.size, 0.5 * df)
    off = np.zeros(k.size)
    tiny = np.finfo(float).tiny
    # the end bins, and bins that are no local maximum in log (flat or convex), keep the bin
    inner = np.flatnonzero((k > 0) & (k < a_all.size - 1))
    ki = k[inner]
    al, be, ga = (np.log(np.maximum(a_all[ki + j], tiny)) for j in (-1, 0, 1))
    den = al - 2.0 * be + ga
    peak = den < 0.0
    inner, ki, al, be, ga, den = inner[peak], ki[peak], al[peak], be[peak], ga[peak], den[peak]
    p = np.clip(0.5 * (al - ga) / den, -0.5, 0.5)
    amp[inner] = np.exp(be - 0.25 * (al - ga) * p)
    # bias bound only holds for Hann; other windows get a conservative 0.05 bin
    hann = spec.window in ("hann", "hanning")
    bias = HANN_LOG_PARABOLA_BIAS_BINS if hann else 0.05
    var = np.full(ki.size, bias**2)
    if hann:
        var += (CLUSTER_SIGMA_PER_EXCESS_BIN * excess_spread_bins_many(spec, ki)) ** 2
    if floor is not None:
        fl = np.asarray(floor, float)
        terms = []
        for j, grad in ((-1, (0.5 - p) / den), (0, 2.0 * p / den), (1, -(0.5 + p) / den)):
            snr = np.maximum(a_all[ki + j], tiny) / np.maximum(fl[ki + j], tiny)
            sig_ln = 1.0 / (_RAYLEIGH_MEDIAN * snr)
            if spec.kind == "psd":
                # the floor of a PSD is a power; ln PSD noise is about 2 sigma_ln of amplitude at
                # amplitude SNR sqrt(snr), i.e. 2 / (1.18 sqrt(snr)); vertex unaffected by the 2
                sig_ln = 2.0 / (_RAYLEIGH_MEDIAN * np.sqrt(snr))
            terms.append((grad * sig_ln) ** 2)
        var += (terms[0] + terms[1]) + terms[2]  # numpy's order for a sum of three
    freq[inner] = spec.frequency_hz[ki] + p * df
    unc[inner] = np.sqrt(var) * df
    off[inner] = p
    return freq, amp, unc, off


@dataclass(frozen=True)
class ModeFit:
    """Result of :func:`fit_mode`: natural frequency, half-power half-bandwidth and a one-sigma uncertainty.

    ``uncertainty_hz`` is the output-only variance floor of a single-mode
    frequency estimate from a record of length T, ``sqrt(g / (2 pi T))`` with
    ``g = xi f`` the half-bandwidth (the relative form sqrt(xi / (2 pi f T)) of
    GUIDE.md section 4), times the fit window's factor (:func:`fit_window_factor`: the
    window holds only a few half-bandwidths of a damped mode), and at least the bin-level
    bias bound; a split fit's is :data:`SPLIT_FIT_UNCERTAINTY_FACTOR` floors.
    """

    frequency_hz: float
    half_bandwidth_hz: float
    uncertainty_hz: float


def fit_mode(
    spec: Spectrum,
    index: int,
    *,
    half_width_bins: int | None = None,
    max_shift_bins: float = 3.0,
    max_shift_bandwidths: float = 3.0,
    min_peak_to_background: float = 3.0,
    max_damping_ratio: float = 0.06,
    gain: Callable[[np.ndarray], np.ndarray] | None = None,
    exclude_hz: tuple[float, ...] = (),
    exclude_half_width_hz: float = 0.0,
    split_hz: float = 0.0,
) -> ModeFit | None:
    """Fit a single-mode acceleration response to the periodogram around bin ``index``.

    For a lightly damped mode under broadband (ambient) excitation the spectrum
    is a cluster of random ripples whose envelope is the mode's response; the
    maximum bin wanders with the ripples, a fit of the envelope uses every bin of
    the cluster. The model is the acceleration response of one mode to white
    force plus a power-law background,

        S(f) = c (f/f0)^4 / ((f0^2 - f^2)^2 / (4 f0^2) + g^2) + n (f/f_k)^b,

    fitted to the power ``A^2`` over ``+-max(15 bins, 8 % of f)`` by minimising
    the Whittle negative log-likelihood ``sum(ln S + P / S)`` (periodogram
    ordinates are exponentially distributed). ``g`` is the half-power
    half-bandwidth (about xi f). Returns ``None`` when the fit fails, ends on the
    window's edge, is broader than ``max_damping_ratio`` (g > xi_max f:
    footbridge modes, pedestrians included, stay well below 6 %), leaves the
    mode less than ``min_peak_to_background`` times the background (power) at
    its centre, or moves further from the peak bin than
    ``max(max_shift_bins bins, max_shift_bandwidths g)``: a strongly damped
    mode's top ripple may lie a bandwidth away from its centre (measured:
    2.5 % at xi = 2 %), a lightly damped one's within a bin or two. At 1.5 g the
    limit rejected 5 of 400 synthetic single-mode records (xi = 1.5-2 %, 30 s)
    whose top ripple sat beyond it, and the caller then fell back on that
    ripple; 3 g rejects none (``tests/signal/test_interpolate.py``).

    ``gain``: a known power transfer |H(f)|^2 between the bridge and the sensor
    (the pedestrian's body, :func:`pedsense.signal.added_mass.body_power_gain`),
    multiplied onto the mode term. Its slope across the window would otherwise
    pull the centre by about ``s W g / (pi f)`` (s the log-log slope, W the
    window half-width): measured -0.44 % for a walker on a 6.5 Hz mode at 1.8 %
    damping, where the spectrum's own peak moves only -0.05 %.

    ``exclude_hz``: frequencies (forced lines) whose bins within ``exclude_half_width_hz``
    are left out of the likelihood; the fit fails (``None``) if the peak bin itself is
    excluded, fewer than 9 bins remain or the fitted centre lies in an excluded gap.

    ``split_hz`` > 0: a moving sensor's mode n, whose record is the response times
    ``sin(n pi v t / L)`` and whose expected periodogram is therefore the mean of the mode term
    at ``f - split_hz`` and ``f + split_hz`` (``split_hz = n v / (2L)``, the camel humps of
    :mod:`pedsense.signal.humps`). One model covers both regimes: humps apart when the
    half-bandwidth is below the split, one broadened cluster when above. The uncertainty is
    :data:`SPLIT_FIT_UNCERTAINTY_FACTOR` times the variance floor.
    """
    k = int(index)
    res = spec.resolution_hz
    df = spec.bin_spacing_hz
    f_all = spec.frequency_hz
    if half_width_bins is None:
        half_width_bins = max(15, int(round(0.08 * f_all[k] / df)))
    lo, hi = max(k - half_width_bins, 1), min(k + half_width_bins + 1, f_all.size)
    if hi - lo < 9:
        return None
    ff = f_all[lo:hi]
    pw = spec.amplitude[lo:hi] ** (2 if spec.kind == "amplitude" else 1)
    if exclude_hz and exclude_half_width_hz > 0:
        keep = np.ones(ff.size, dtype=bool)
        for fx in exclude_hz:
            keep &= np.abs(ff - fx) > exclude_half_width_hz
        if not keep[k - lo] or keep.sum() < 9:
            return None
        ff, pw = ff[keep], pw[keep]
    scale = float(np.max(pw))
    if not scale > 0:
        return None
    pw = pw / scale
    fk = float(f_all[k])

    lnf = np.log(ff / fk)
    if gain is None:
        gn = np.ones_like(ff)
    else:
        gn = np.asarray(gain(ff), dtype=float)
        if gn.shape != ff.shape or not np.all(np.isfinite(gn) & (gn > 0)):
            return None
        gn = gn / float(np.interp(fk, ff, gn))

    # two starts: the top ripple with a narrow peak, and the cluster's power centroid with
    # the cluster's spread as bandwidth (the ripple likelihood has local minima)
    ln0 = np.log(max(float(np.median(pw)) * 0.3, 1e-12))
    core = np.abs(ff - fk) <= 0.25 * (ff[-1] - ff[0])  # the inner half of the window
    w = pw[core]
    cen = float(np.sum(w * ff[core]) / np.sum(w))
    spread = float(np.sqrt(np.sum(w * (ff[core] - cen) ** 2) / np.sum(w)))
    g1 = max(spread, res)
    starts = [np.array([fk, np.log(res), np.log(res**2), ln0, 0.0]),
              np.array([cen, np.log(g1), np.log(g1**2 * float(np.max(pw))), ln0, 0.0])]
    best = None
    ff, pw, lnf, gn = (np.ascontiguousarray(a, dtype=float) for a in (ff, pw, lnf, gn))
    for th0 in starts:
        r = _fit(th0, float(ff[1]), float(ff[-2]), res, ff, pw, lnf, gn, float(split_hz))
        if best is None or r.fun < best.fun:
            best = r
    if best is None or not best.fun < 1e30:
        return None
    r = best
    fc, g = float(r.x[0]), float(np.exp(r.x[1]))
    if not (np.isfinite(fc) and np.isfinite(g)):
        return None
    if g > max_damping_ratio * fc:
        return None  # far too broad for a footbridge mode: background shape, not a resonance
    # the fitted mode must stand above the fitted background at its centre: a weak
    # peak on a slope otherwise "fits" as a broad mode far from any real one
    mode_at_fc = float(np.exp(r.x[2]) / g**2 * np.interp(fc, ff, gn))
    bg_at_fc = float(np.exp(r.x[3]) * (fc / fk) ** r.x[4])
    if not mode_at_fc >= min_peak_to_background * bg_at_fc:
        return None
    if not ff[1] < fc < ff[-2]:
        return None
    if abs(fc - fk) > max(max_shift_bins * res, max_shift_bandwidths * g):
        return None
    if exclude_half_width_hz > 0 and any(abs(fc - fx) <= exclude_half_width_hz for fx in exclude_hz):
        return None  # centred in a gap the likelihood never saw
    duration = 1.0 / res
    floor = float(np.sqrt(g / (2.0 * np.pi * duration)))
    if split_hz > 0:
        floor *= SPLIT_FIT_UNCERTAINTY_FACTOR
    else:
        floor *= fit_window_factor(0.5 * (f_all[hi - 1] - f_all[lo]) / g)
    sigma = max(floor, HANN_LOG_PARABOLA_BIAS_BINS * df)
    return ModeFit(frequency_hz=fc, half_bandwidth_hz=g, uncertainty_hz=sigma)


@njit(cache=True, error_model="numpy")
def _whittle_nll(th: np.ndarray, ff: np.ndarray, pw: np.ndarray, lnf: np.ndarray,
                 gn: np.ndarray, grad: np.ndarray, split: float) -> float:
    """Whittle NLL sum(ln S + P/S) of the single-mode model of :func:`fit_mode`; fills ``grad``.

    S(f) = e^lc (f/fc)^4 / ((fc^2 - f^2)^2 / (4 fc^2) + e^(2 lg)) + e^(ln + b ln(f/fk)),
    th = (fc, lg, lc, ln, b); with ``split`` > 0 the mode term is the mean of its values at
    f - split and f + split. An invalid point returns 1e30 with a zero gradient.
    """
    fc, lg, lc, ln, b = th[0], th[1], th[2], th[3], th[4]
    grad[:] = 0.0
    if not fc > 0.0:
        return 1e30
    g2 = np.exp(2.0 * lg)
    ec = np.exp(lc)
    val = 0.0
    d0 = d1 = d2 = d3 = d4 = 0.0
    # split > 0: two half-weight copies of the mode term at f -+ split (a moving sensor's humps)
    nshift = 1 if split == 0.0 else 2
    wt = 1.0 / nshift
    for i in range(ff.size):
        m = m_fc = m_lg = 0.0
        for j in range(nshift):
            f = ff[i] if nshift == 1 else (ff[i] - split if j == 0 else ff[i] + split)
            u = fc * fc - f * f
            d = u * u / (4.0 * fc * fc) + g2
            r = f / fc
            mj = wt * ec * r * r * r * r / d * gn[i]
            dd_fc = u / fc - u * u / (2.0 * fc * fc * fc)
            m += mj
            m_fc += mj * (-4.0 / fc) - mj / d * dd_fc
            m_lg += -mj / d * 2.0 * g2
        bg = np.exp(ln + b * lnf[i])
        sp = m + bg
        if not (sp > 0.0 and np.isfinite(sp)):
            grad[:] = 0.0
            return 1e30
        val += np.log(sp) + pw[i] / sp
        w = (sp - pw[i]) / (sp * sp)
        d0 += w * m_fc
        d1 += w * m_lg
        d2 += w * m
        d3 += w * bg
        d4 += w * bg * lnf[i]
    if not np.isfinite(val):
        return 1e30
    grad[0] = d0
    grad[1] = d1
    grad[2] = d2
    grad[3] = d3
    grad[4] = d4
    return val


#: L-BFGS-B's default stopping rules, kept by :func:`_box_bfgs`: the projected gradient's
#: largest component (``pgtol``) and the relative decrease of the objective in a step
#: (``factr`` 1e7 times the machine epsilon).
_PGTOL = 1e-5
_FTOL = 1e7 * np.finfo(float).eps
_MAXITER = 400


class _FitResult:
    """What :func:`_fit` returns: the minimiser ``x`` and its value ``fun``."""

    __slots__ = ("fun", "x")

    def __init__(self, x: np.ndarray, fun: float) -> None:
        self.x, self.fun = x, fun


def _fit(th0: np.ndarray, f_lo: float, f_hi: float, res: float, ff: np.ndarray,
         pw: np.ndarray, lnf: np.ndarray, gn: np.ndarray, split: float) -> _FitResult:
    """Minimise the Whittle likelihood of :func:`fit_mode` from ``th0`` within its bounds
    (the centre inside the window, the half-bandwidth between 1e-3 and 50 bins, the
    background's slope within +-4), with :func:`_box_bfgs`."""
    inf = np.inf
    lo = np.array([f_lo, np.log(1e-3 * res), -inf, -inf, -4.0])
    hi = np.array([f_hi, np.log(50 * res), inf, inf, 4.0])
    x, fun = _box_bfgs(np.asarray(th0, dtype=float), lo, hi, ff, pw, lnf, gn, split,
                       _MAXITER, _PGTOL, _FTOL)
    return _FitResult(x, fun)


@njit(cache=True, error_model="numpy")
def _box_bfgs(x0: np.ndarray, lo: np.ndarray, hi: np.ndarray, ff: np.ndarray, pw: np.ndarray,
              lnf: np.ndarray, gn: np.ndarray, split: float, maxiter: int, pgtol: float,
              ftol: float) -> tuple[np.ndarray, float]:
    """Minimise :func:`_whittle_nll` over the box ``lo <= x <= hi``: an active-set BFGS.

    A dense BFGS inverse Hessian (the problem has five parameters) steers the variables
    that the gradient does not press against a bound; a step never leaves the box (it is cut
    where the first variable meets its bound, which then joins the active set); the line
    search backtracks to the Armijo condition and extrapolates, up to the box, while the
    slope stays steep (the curvature half of the Wolfe conditions); L-BFGS-B's stopping rules
    (projected gradient below ``pgtol``, or a relative decrease below ``ftol`` after a full
    step). It runs entirely compiled: scipy's ``minimize`` spent ~8x the likelihood's own
    cost per evaluation in Python bookkeeping.
    """
    n = x0.size
    x = np.minimum(np.maximum(x0, lo), hi)
    g = np.empty(n)
    f = _whittle_nll(x, ff, pw, lnf, gn, g, split)
    h = np.eye(n)
    scaled = False
    g1 = np.empty(n)
    x1 = np.empty(n)
    x2 = np.empty(n)
    g2 = np.empty(n)
    d = np.empty(n)
    free = np.empty(n, dtype=np.bool_)
    for _it in range(maxiter):
        # projected gradient (L-BFGS-B's): how far a unit gradient step moves inside the box
        pg = 0.0
        for i in range(n):
            pg = max(pg, abs(min(max(x[i] - g[i], lo[i]), hi[i]) - x[i]))
        if pg <= pgtol or f >= 1e30:
            break
        for i in range(n):
            free[i] = not ((x[i] <= lo[i] and g[i] > 0.0) or (x[i] >= hi[i] and g[i] < 0.0))
        slope = 0.0
        for i in range(n):
            d[i] = 0.0
            if free[i]:
                for j in range(n):
                    if free[j]:
                        d[i] -= h[i, j] * g[j]
            slope += d[i] * g[i]
        if not slope < 0.0:  # not a descent direction: restart from steepest descent
            h[:, :] = np.eye(n)
            scaled = False
            slope = 0.0
            for i in range(n):
                d[i] = -g[i] if free[i] else 0.0
                slope += d[i] * g[i]
            if not slope < 0.0:
                break
        # first step (or after a restart): as L-BFGS-B, at most a unit length
        t0 = t = 1.0 if scaled else min(1.0, 1.0 / np.sqrt(np.sum(d * d)))
        accepted = False
        fn = f
        for _ls in range(60):
            for i in range(n):
                x1[i] = min(max(x[i] + t * d[i], lo[i]), hi[i])
            fn = _whittle_nll(x1, ff, pw, lnf, gn, g1, split)
            if fn < 1e30 and fn <= f + 1e-4 * t * slope:
                accepted = True
                break
            t *= 0.5
        if not accepted:
            break
        if t == t0:  # extrapolate while the end of the step is still steeply downhill
            for _ex in range(30):
                dphi = 0.0
                for i in range(n):
                    dphi += g1[i] * d[i]
                if not dphi < 0.9 * slope:
                    break
                t2 = 2.0 * t
                for i in range(n):
                    x2[i] = min(max(x[i] + t2 * d[i], lo[i]), hi[i])
                f2 = _whittle_nll(x2, ff, pw, lnf, gn, g2, split)
                if not (f2 < fn and f2 <= f + 1e-4 * t2 * slope):
                    break
                t = t0 = t2
                x1[:] = x2
                g1[:] = g2
                fn = f2
        s = x1 - x
        y = g1 - g
        # a small decrease ends the search only after a full step: one cut short by the
        # backtracking says the direction was poor, not that the minimum is reached
        done = t == t0 and (f - fn) <= ftol * max(abs(f), abs(fn), 1.0)
        x[:] = x1
        g[:] = g1
        f = fn
        if done:
            break
        sy = np.sum(s * y)
        if sy > 1e-10 * np.sqrt(np.sum(s * s) * np.sum(y * y)):
            if not scaled:  # the usual initial scaling of the inverse Hessian
                h[:, :] = np.eye(n) * (sy / np.sum(y * y))
                scaled = True
            rho = 1.0 / sy
            hy = np.zeros(n)
            for i in range(n):
                for j in range(n):
                    hy[i] += h[i, j] * y[j]
            yhy = np.sum(y * hy)
            for i in range(n):
                for j in range(n):
                    h[i, j] += (rho * rho * yhy + rho) * s[i] * s[j] \
                        - rho * (hy[i] * s[j] + s[i] * hy[j])
    return x, f
