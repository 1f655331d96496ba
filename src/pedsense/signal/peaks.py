"""Automatic peak picking without prior knowledge: a noise floor from the spectrum itself, SNR, prominence."""

from __future__ import annotations

import numpy as np
import scipy.ndimage
import scipy.signal

from pedsense.errors import InputError
from pedsense.signal.interpolate import log_parabola
from pedsense.signal.types import Peak, Spectrum

#: Default analysis band lower edge (Hz): below it lie the quasi-static and drift content.
DEFAULT_BAND_LOW_HZ = 1.0
#: Default upper band edge as a fraction of the Nyquist frequency.
DEFAULT_BAND_HIGH_FRACTION = 0.9


def _db(spec: Spectrum, values: np.ndarray) -> np.ndarray:
    """dB of amplitude (20 log10) or of power (10 log10) so that dB differences mean the same."""
    tiny = np.finfo(float).tiny
    factor = 20.0 if spec.kind == "amplitude" else 10.0
    return factor * np.log10(np.maximum(values, tiny))


def resolve_band(spec: Spectrum, band_hz: tuple[float, float | None] | None) -> tuple[float, float]:
    """Turn a ``(low, high | None)`` band into numbers, checking it against the spectrum.

    ``None`` for the upper edge means 90 % of the Nyquist frequency. An edge at or
    above Nyquist, a negative edge or an empty band raises :class:`InputError`.
    """
    nyq = spec.nyquist_hz
    lo, hi = (DEFAULT_BAND_LOW_HZ, None) if band_hz is None else band_hz
    lo = DEFAULT_BAND_LOW_HZ if lo is None else float(lo)
    hi = DEFAULT_BAND_HIGH_FRACTION * nyq if hi is None else float(hi)
    if not (np.isfinite(lo) and np.isfinite(hi)):
        raise InputError(f"band edges must be finite numbers, got {lo}, {hi}")
    if lo < 0:
        raise InputError(f"band lower edge {lo:g} Hz is negative")
    if hi > nyq or lo >= nyq:
        raise InputError(
            f"band {lo:g}-{hi:g} Hz reaches above the Nyquist frequency {nyq:g} Hz "
            f"of a {spec.sample_rate_hz:g} Hz record"
        )
    if hi <= lo + 3 * spec.bin_spacing_hz:
        raise InputError(f"band {lo:g}-{hi:g} Hz is empty or narrower than three bins")
    return lo, hi


def noise_floor(spec: Spectrum, window_hz: float = 2.0, min_bins: int = 31,
                ignore: np.ndarray | None = None) -> np.ndarray:
    """Running median of the spectrum over ``window_hz`` (at least ``min_bins`` bins, odd).

    A running median ignores narrow peaks (a lightly damped mode occupies a few
    bins), so it follows the broadband level that noise and the pedestrian's own
    heavily damped response produce. For a noise-only amplitude spectrum it
    equals the Rayleigh median, 1.18 sigma.

    ``ignore`` (a boolean mask over the bins) leaves bins out of every window: the
    median runs over the remaining bins in order and each ignored bin takes the
    floor of its nearest kept neighbours. Bins emptied by regressing lines out of a
    record are not noise; left in, they drag a short record's median down (two
    lines remove about 14 of 31 bins, which lowers the floor by about 8 dB).
    """
    if window_hz <= 0:
        raise InputError(f"noise-floor window must be positive, got {window_hz}")
    size = max(int(min_bins), int(round(window_hz / spec.bin_spacing_hz)))
    amp = spec.amplitude
    keep = None if ignore is None else ~np.asarray(ignore, bool)
    if keep is not None and (keep.shape != amp.shape or keep.all()):
        keep = None
    if keep is not None and keep.sum() < 3:
        keep = None
    if keep is not None:
        amp = amp[keep]
    size += 1 - size % 2
    size = min(size, amp.size - (1 - amp.size % 2))
    floor = scipy.ndimage.median_filter(amp, size=max(size, 1), mode="nearest")
    if keep is None:
        return floor
    idx = np.flatnonzero(keep)
    return np.interp(np.arange(spec.amplitude.size), idx, floor)


#: White-noise calibration of :func:`find_peaks` (Hann amplitude spectrum, running-median
#: floor, log-parabola SNR): noise peaks per independent bin with SNR >= s dB follow
#: log10(rate) = a + b s. Fitted (weighted by counts) at 9-15 dB to 686 400 bins of white
#: noise (10, 22 and 60 s at 100 Hz, band 1-45 Hz): 6.1e-3 at 9 dB, 1.6e-4 at 12 dB,
#: 1.7e-5 at 14 dB. The tail is heavier than Rayleigh's (the running median fluctuates),
#: and the straight line is conservative above 15 dB, where no noise peak was seen.
NOISE_PEAK_RATE_LOG10 = (2.385, -0.509)


def noise_peak_rate(snr_db: float) -> float:
    """Expected noise peaks per independent bin at ``snr_db`` or more (white-noise calibration)."""
    a, b = NOISE_PEAK_RATE_LOG10
    return float(10.0 ** (a + b * float(snr_db)))


def false_alarm_probability(snr_db: float, n_bins: float) -> float:
    """Probability that noise alone puts a peak of ``snr_db`` or more somewhere in ``n_bins`` bins.

    ``n_bins`` counts independent bins (band width over the resolution 1/T). Poisson
    in the calibrated :func:`noise_peak_rate`: ``1 - exp(-rate * n_bins)``. It judges a
    peak against white noise at the local floor only; a walker's record has other
    structure, and there a mode with a small probability is wrong more often
    (docs/identification.md, "Noise p-value").
    """
    if not np.isfinite(snr_db):
        return 1.0 if snr_db < 0 else 0.0
    return float(-np.expm1(-noise_peak_rate(snr_db) * max(float(n_bins), 0.0)))


def find_peaks(
    spec: Spectrum,
    *,
    band_hz: tuple[float, float | None] | None = (DEFAULT_BAND_LOW_HZ, None),
    min_snr_db: float = 6.0,
    min_prominence_db: float = 3.0,
    floor: np.ndarray | None = None,
    floor_window_hz: float = 2.0,
) -> list[Peak]:
    """All local maxima in ``band_hz`` standing ``min_snr_db`` above the running-median floor.

    Each returned :class:`Peak` (label ``"unknown"``) has its log-parabola
    frequency, interpolated amplitude, SNR (linear amplitude ratio to the floor;
    for a PSD the square root of the power ratio, so thresholds in dB mean the
    same), prominence in dB and the uncertainty from :func:`log_parabola`.
    Ascending in frequency.
    """
    lo, hi = resolve_band(spec, band_hz)
    if floor is None:
        floor = noise_floor(spec, floor_window_hz)
    db = _db(spec, spec.amplitude)
    idx, props = scipy.signal.find_peaks(db, prominence=min_prominence_db)
    f = spec.frequency_hz
    out: list[Peak] = []
    for k, prom in zip(idx, props["prominences"], strict=True):
        if not (lo <= f[k] <= hi):
            continue
        ratio = spec.amplitude[k] / max(floor[k], np.finfo(float).tiny)
        snr = float(ratio if spec.kind == "amplitude" else np.sqrt(ratio))
        if 20.0 * np.log10(snr) < min_snr_db:
            continue
        sub = log_parabola(spec, int(k), floor)
        fl = max(float(floor[k]), np.finfo(float).tiny)
        snr_i = sub.amplitude / fl if spec.kind == "amplitude" else np.sqrt(sub.amplitude / fl)
        out.append(
            Peak(
                frequency_hz=sub.frequency_hz,
                amplitude=sub.amplitude,
                snr=float(snr_i),
                label="unknown",
                uncertainty_hz=sub.uncertainty_hz,
                prominence_db=float(prom),
                bin_frequency_hz=float(f[k]),
            )
        )
    return out


def snr_db_at(spec: Spectrum, floor: np.ndarray, frequency_hz: float, half_width_hz: float) -> float:
    """Largest SNR (dB) of the spectrum within ``frequency_hz +- half_width_hz`` (-inf if outside)."""
    f = spec.frequency_hz
    sel = (f >= frequency_hz - half_width_hz) & (f <= frequency_hz + half_width_hz)
    if not np.any(sel):
        return float("-inf")
    tiny = np.finfo(float).tiny
    ratio = np.max(spec.amplitude[sel] / np.maximum(floor[sel], tiny))
    factor = 20.0 if spec.kind == "amplitude" else 10.0
    return float(factor * np.log10(max(ratio, tiny)))


def skirt_peaks(
    peaks: list[Peak],
    resolution_hz: float,
    candidates: set[int],
    *,
    core_bins: float = 5.0,
    slope_db_per_bin: float = 0.6,
    max_bins: float = 40.0,
    relative_width: float = 0.004,
) -> set[int]:
    """Indices (into ``peaks``) of peaks that are skirt ripples of a stronger neighbour.

    A lightly damped mode driven by broadband (ambient) force shows in a finite
    record as a cluster: the response spectrum |H| F decays only as 1/offset and
    the random force spectrum F makes it ripple, so neighbours within a few bins
    can come within 2 dB of the maximum (measured on the paper's standing
    scenario over 20 seeds: within -2 dB up to 4 bins, -12 dB at 10 bins,
    -16 dB at 25 bins). Peak p is a ripple of a stronger candidate q at distance
    d (in units of max(bin, ``relative_width`` * f)) when ``d <= core_bins`` or when
    it is at least ``slope_db_per_bin * (d - core_bins)`` dB weaker, up to
    ``max_bins``. Only peaks in ``candidates`` act as dominators (pacing lines
    have clean, window-limited skirts and are left out).
    """
    out: set[int] = set()
    for i, p in enumerate(peaks):
        for j in candidates:
            q = peaks[j]
            if j == i or q.amplitude <= p.amplitude:
                continue
            unit = max(resolution_hz, relative_width * q.frequency_hz)
            d = abs(p.frequency_hz - q.frequency_hz) / unit
            if d > max_bins:
                continue
            level = 20.0 * np.log10(q.amplitude / p.amplitude)
            if d <= core_bins or level >= slope_db_per_bin * (d - core_bins):
                out.add(i)
                break
    return out
