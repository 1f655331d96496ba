"""A walker in resonance: a bridge mode inside a pacing line's blank, read from the line.

Where a pacing harmonic k f_p lies within a bin or two of a bridge mode, the mode's own
peak is inside the pacing blank (:func:`pacing.blank_half_width_hz`) and is lost: the
bridge's response there *is* the forced line. The line still carries the mode in its
time course. A walker crossing a simply supported span at constant speed applies the
harmonic through the first mode's shape, F cos(w t) sin(pi t / T), and the phone feels
the modal response through the same shape. The mode obeys, from rest,

    q'' + 2 xi W q' + W^2 q = sin(pi t / T) e^{i w t},

and the phone measures d^2/dt^2 [q(t) sin(pi t / T)] (``acceleration=True``), through the
body's transmissibility H(f) where one is given (``transfer``). Near resonance the
response builds up over the crossing; far from it, it follows the force (quasi-static).

:func:`fit_resonant_line` fits the Hann spectrum's bins within ``band_bins`` of the line
by least squares: a steady tone (the gait's own line; two real columns) plus that modal
response (two real columns, the real and imaginary parts), over a grid of W within
``half_width_bins`` of the line and of xi. It returns the best W and xi and the gain of
the fit over the tone alone. A large gain with the best W at the line is the evidence
of resonance; a line far from every mode is fitted best by a W at the grid's edge,
where the response is quasi-static (on the walks of the dev validation seeds, 1 of
1 885 pacing lines with no FE mode within their blank had a gain of 20 dB with the best W
within one bin of the line, against 34 of 83 with one: docs/identification.md step 5c).

The closed form: the response to e^{i nu t} from rest is
P e^{i nu t} + A e^{s1 t} + B e^{s2 t} with P = 1 / (W^2 - nu^2 + 2 i xi W nu),
s1,2 = -xi W +- i W sqrt(1 - xi^2), A = P (s2 - i nu) / (s1 - s2), B = -P - A; the
forcing sin(pi t/T) e^{i w t} is (e^{i nu+ t} - e^{i nu- t}) / 2i with nu+- = w +- pi/T.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from pedsense.errors import InputError

#: Damping ratios tried (the validation draw's bridges have 0-2 %; the walker adds some).
DAMPING_GRID = (0.005, 0.01, 0.02, 0.03)


@dataclass(frozen=True)
class ResonantLine:
    """The best single-mode fit to one pacing line's crossing response."""

    line_hz: float
    frequency_hz: float
    damping_ratio: float
    gain_db: float  # residual power of tone alone over tone + mode, in dB
    resolution_hz: float
    excess_db: float = float("nan")  # residual of tone + mode over the noise expected there

    @property
    def offset_bins(self) -> float:
        """Where the fitted mode lies from the line, in bins (signed)."""
        return (self.frequency_hz - self.line_hz) / self.resolution_hz


def _hann_dft_of_exponentials(sig: np.ndarray, n: int, dt: float, freqs_hz: np.ndarray) -> np.ndarray:
    """sum_k h_k exp(sig k dt) exp(-2 pi i f k dt) for every ``sig`` and bin: the Hann window
    ``np.hanning(n)`` is 0.5 - 0.25 e^{i theta k} - 0.25 e^{-i theta k} with theta = 2 pi / (n - 1),
    so each term is a geometric series. ``sig`` (...,), result (..., len(freqs))."""
    theta = 2.0 * np.pi / (n - 1)
    base = sig[..., None] * dt - 2j * np.pi * freqs_hz * dt
    z0 = np.exp(base)
    zn0 = np.exp(n * base)
    out = np.zeros(base.shape, dtype=complex)
    for weight, shift in ((0.5, 0.0), (-0.25, theta), (-0.25, -theta)):
        z = z0 * np.exp(1j * shift)
        zn = zn0 * np.exp(1j * n * shift)
        one = np.abs(1.0 - z) < 1e-12
        out += weight * np.where(one, n, (1.0 - zn) / np.where(one, 1.0, 1.0 - z))
    return out


def _response_dfts(n: int, dt: float, line_hz: float, freqs_hz: np.ndarray, xis: np.ndarray,
                   bins_hz: np.ndarray, acceleration: bool = False) -> tuple[np.ndarray, np.ndarray]:
    """Hann DFTs at ``bins_hz`` of Re and Im of q(t) sin(pi t / T) for every (W, xi) pair.

    q is written as a sum of exponentials (module docstring), so is its product with
    the envelope, and each exponential's windowed DFT is a geometric series: the cost
    does not grow with the record's length. Shapes (len(freqs), len(bins))."""
    duration = n * dt
    om = 2.0 * np.pi * freqs_hz[:, None]
    xi = xis[:, None]
    wd = om * np.sqrt(1.0 - xi * xi)
    s1 = -xi * om + 1j * wd
    s2 = -xi * om - 1j * wd
    w = 2.0 * np.pi * line_hz
    coef, rate = [], []
    for sign, nu in ((1.0, w + np.pi / duration), (-1.0, w - np.pi / duration)):
        p = 1.0 / (om * om - nu * nu + 2j * xi * om * nu)
        a = p * (s2 - 1j * nu) / (s1 - s2)
        b = -p - a
        for c, r in ((p, np.full(om.shape, 1j * nu)), (a, s1), (b, s2)):
            for env_sign in (1.0, -1.0):  # sin(pi t/T) = (e^{i pi t/T} - e^{-i pi t/T}) / 2i
                coef.append(sign * env_sign * c / (2j * 2j))
                rate.append(r + env_sign * 1j * np.pi / duration)
    sig = np.concatenate(rate, axis=1)  # (G, 12)
    alpha = np.concatenate(coef, axis=1)
    if acceleration:  # the phone measures d^2/dt^2 of q(t) sin(pi t / T)
        alpha = alpha * sig * sig
    d = _hann_dft_of_exponentials(sig, n, dt, bins_hz)  # (G, 12, B)
    d_conj = _hann_dft_of_exponentials(np.conj(sig), n, dt, bins_hz)
    a3, ac3 = alpha[..., None], np.conj(alpha)[..., None]
    re = np.sum(a3 * d + ac3 * d_conj, axis=1) / 2.0
    im = np.sum(a3 * d - ac3 * d_conj, axis=1) / 2j
    return re, im


def fit_resonant_line(
    values: np.ndarray,
    sample_rate_hz: float,
    line_hz: float,
    *,
    half_width_bins: float = 3.5,
    band_bins: float = 6.0,
    step_bins: float = 0.25,
    refine_step_bins: float = 0.05,
    damping: tuple[float, ...] = DAMPING_GRID,
    acceleration: bool = True,
    transfer: Callable[[np.ndarray], np.ndarray] | None = None,
) -> ResonantLine:
    """Fit a steady tone plus one crossing-modulated mode to the line at ``line_hz``.

    ``values`` is one crossing (the record's length is the crossing time T), in m/s^2.
    The grid covers ``line_hz +- half_width_bins`` bins in steps of ``step_bins``, then
    ``+-step_bins`` around the best in steps of ``refine_step_bins``, for each damping
    ratio in ``damping``. ``acceleration``: the phone measures the second derivative of
    the modal response (False: the response itself). ``transfer``: a callable giving the
    complex gain H(f) between the bridge and the phone at an array of frequencies (Hz),
    e.g. the walking body's transmissibility; None is H = 1.
    """
    x = np.asarray(values, dtype=float)
    if x.ndim != 1 or x.size < 16 or not np.all(np.isfinite(x)):
        raise InputError("fit_resonant_line needs a finite 1-D record of at least 16 samples")
    if not sample_rate_hz > 0:
        raise InputError(f"sample rate must be positive, got {sample_rate_hz}")
    n = x.size
    duration = n / sample_rate_hz
    res = 1.0 / duration
    if not 0.0 < line_hz - half_width_bins * res or line_hz + band_bins * res >= 0.5 * sample_rate_hz:
        raise InputError(f"line {line_hz} Hz too close to 0 Hz or Nyquist for the fit")
    dt = 1.0 / sample_rate_hz
    t = np.arange(n) * dt
    y = x - np.polyval(np.polyfit(t, x, 1), t)
    freqs = np.fft.rfftfreq(n, dt)
    spec = np.fft.rfft(np.hanning(n) * y)
    dist = np.abs(freqs - line_hz) / res
    near = dist <= band_bins
    bins, target = freqs[near], spec[near]
    # the noise beside the band: median |Y|^2 of the next 30 bins each side (exponential:
    # mean = median / ln 2), what the fit's residual would be if the model were exact
    side = np.abs(spec[(dist > band_bins + 1) & (dist <= band_bins + 31)]) ** 2
    noise_rss = target.size * float(np.median(side)) / np.log(2.0) if side.size else np.nan
    target = np.concatenate([target.real, target.imag])
    w = 2.0 * np.pi * line_hz
    # the tone: cos = (e^{iwt} + e^{-iwt}) / 2, sin = (e^{iwt} - e^{-iwt}) / 2i
    d_pos, d_neg = _hann_dft_of_exponentials(np.array([1j * w, -1j * w]), n, dt, bins)
    tone = np.column_stack([np.concatenate([c.real, c.imag])
                            for c in ((d_pos + d_neg) / 2.0, (d_pos - d_neg) / 2j)])
    q, _ = np.linalg.qr(tone)
    target_perp = target - q @ (q.T @ target)
    rss_tone = float(target_perp @ target_perp)
    xis = np.asarray(damping, dtype=float)

    def best_on(grid_hz: np.ndarray) -> tuple[float, float, float]:
        ff = np.repeat(grid_hz, xis.size)
        zz = np.tile(xis, grid_hz.size)
        re, im = _response_dfts(n, dt, line_hz, ff, zz, bins, acceleration=acceleration)
        if transfer is not None:
            h = transfer(bins)
            re, im = re * h, im * h
        cols = [np.concatenate([c.real, c.imag], axis=1) for c in (re, im)]  # (G, rows) each
        cols = [c - (c @ q) @ q.T for c in cols]  # the tone projected out
        r, i = cols
        grr, gii, gri = np.sum(r * r, 1), np.sum(i * i, 1), np.sum(r * i, 1)
        br, bi = r @ target_perp, i @ target_perp
        det = grr * gii - gri * gri
        ok = det > 1e-12 * np.maximum(grr * gii, 1e-300)
        det = np.where(ok, det, 1.0)
        explained = np.where(ok, (gii * br * br - 2.0 * gri * br * bi + grr * bi * bi) / det, 0.0)
        j = int(np.argmax(explained))
        return rss_tone - float(explained[j]), float(ff[j]), float(zz[j])

    coarse = line_hz + np.arange(-half_width_bins, half_width_bins + 1e-9, step_bins) * res
    _, f0, _ = best_on(coarse)
    fine = f0 + np.arange(-step_bins, step_bins + 1e-9, refine_step_bins) * res
    rss, f_best, xi_best = best_on(fine)
    gain = 10.0 * np.log10(rss_tone / rss) if rss > 0 else float("inf")
    excess = 10.0 * np.log10(rss / noise_rss) if noise_rss > 0 and rss > 0 else float("nan")
    return ResonantLine(line_hz=float(line_hz), frequency_hz=f_best, damping_ratio=xi_best,
                        gain_db=float(gain), resolution_hz=res, excess_db=float(excess))
