"""Sub-bin peak location: a parabola through the log-amplitude of three bins, with an uncertainty.

For a Hann-windowed sinusoid the log-parabola's bias is at most 0.016 bin
(measured over the whole bin; it is zero at bin centres and half-bins). It stays
robust when the moving sensor's envelope acts as a second window, where
window-exact formulas (Grandke, Jacobsen) lose accuracy (GUIDE.md §6).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pedsense.signal.types import Spectrum

#: Largest bias of the log-parabola on a Hann-windowed pure tone, in bins.
HANN_LOG_PARABOLA_BIAS_BINS = 0.016
#: Rayleigh median: the running-median floor of noise-only amplitude is sigma * sqrt(2 ln 2).
_RAYLEIGH_MEDIAN = float(np.sqrt(2.0 * np.log(2.0)))


@dataclass(frozen=True)
class SubBin:
    """Result of :func:`log_parabola`: frequency, amplitude, one-sigma uncertainty, offset in bins."""

    frequency_hz: float
    amplitude: float
    uncertainty_hz: float
    offset_bins: float


def log_parabola(
    spec: Spectrum, index: int, floor: np.ndarray | None = None
) -> SubBin:
    """Interpolate the peak at bin ``index`` of ``spec`` with a parabola on ln(amplitude).

    ``p = (a - c) / (2 (a - 2b + c))`` with ``a, b, c`` the log amplitudes at
    ``index - 1, index, index + 1``, clipped to [-0.5, 0.5] bin.

    The uncertainty (one sigma) combines the bias bound of the method with the
    propagation of additive noise: each bin's log amplitude is perturbed by about
    ``1 / (1.18 * SNR_k)`` where ``SNR_k`` is its amplitude over the noise
    ``floor`` (the running median, a Rayleigh median). Without ``floor`` only the
    bias term is reported. For a PSD, log(PSD) = 2 log(amplitude) gives the same
    vertex; the noise term is halved accordingly.
    """
    a_all = spec.amplitude
    df = spec.bin_spacing_hz
    k = int(index)
    if k <= 0 or k >= a_all.size - 1:
        return SubBin(float(spec.frequency_hz[k]), float(a_all[k]),
                      0.5 * df, 0.0)
    tiny = np.finfo(float).tiny
    y = np.log(np.maximum(a_all[k - 1:k + 2], tiny))
    al, be, ga = float(y[0]), float(y[1]), float(y[2])
    den = al - 2.0 * be + ga
    if not den < 0.0:  # not a local maximum in log (flat or convex): no refinement
        return SubBin(float(spec.frequency_hz[k]), float(a_all[k]), 0.5 * df, 0.0)
    p = 0.5 * (al - ga) / den
    p = float(np.clip(p, -0.5, 0.5))
    ln_peak = be - 0.25 * (al - ga) * p
    amp = float(np.exp(ln_peak))
    # bias bound only holds for Hann; other windows get a conservative 0.05 bin
    bias = HANN_LOG_PARABOLA_BIAS_BINS if spec.window in ("hann", "hanning") else 0.05
    var = bias**2
    if floor is not None:
        fl = np.asarray(floor, float)[k - 1:k + 2]
        snr = np.maximum(a_all[k - 1:k + 2], tiny) / np.maximum(fl, tiny)
        sig_ln = 1.0 / (_RAYLEIGH_MEDIAN * snr)
        if spec.kind == "psd":
            # the floor of a PSD is a power; ln PSD noise is about 2 sigma_ln of amplitude at
            # amplitude SNR sqrt(snr), i.e. 2 / (1.18 sqrt(snr)); vertex unaffected by the factor 2
            sig_ln = 2.0 / (_RAYLEIGH_MEDIAN * np.sqrt(snr))
        grads = np.array([(0.5 - p) / den, 2.0 * p / den, -(0.5 + p) / den])
        var += float(np.sum((grads * sig_ln) ** 2))
    return SubBin(
        frequency_hz=float(spec.frequency_hz[k] + p * df),
        amplitude=amp,
        uncertainty_hz=float(np.sqrt(var) * df),
        offset_bins=p,
    )
