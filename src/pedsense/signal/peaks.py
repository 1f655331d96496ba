"""Automatic peak picking without prior knowledge: a noise floor from the spectrum itself, SNR, prominence."""

from __future__ import annotations

import numpy as np
import scipy.ndimage
import scipy.signal
from numba import njit

from pedsense.errors import InputError
from pedsense.signal.interpolate import log_parabola_many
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


#: The noise floor's window widens with frequency to this fraction of it (Hz per Hz; the
#: window ``f -+ 0.25 f``), where that is wider than ``window_hz``: a damped mode's bandwidth
#: grows as xi f (:func:`noise_floor`).
FLOOR_RELATIVE_WINDOW = 0.5
#: Successive window widths of the widening, as a factor (the window at f is the widest of
#: these that fits ``FLOOR_RELATIVE_WINDOW f``, so up to this factor narrower).
_FLOOR_WIDTH_STEP = 1.25


def _window_bins(window_hz: float, min_bins: int, df: float, n: int) -> tuple[int, int]:
    """The running median's window in bins, ``window_hz`` wide and at least ``min_bins``, odd,
    and no wider than ``top``, the widest odd window ``n`` bins hold: ``(size, top)``."""
    size = max(int(min_bins), int(round(window_hz / df)))
    size += 1 - size % 2
    top = n - (1 - n % 2)
    return min(size, top), top


def _widening(f: np.ndarray, df: float, size: int, top: int, lo: float, hi: float,
              relative_window: float, kept: bool = False):
    """The rungs of :func:`noise_floor`'s widening: ``(width, mask)`` for odd window widths
    (bins) growing by :data:`_FLOOR_WIDTH_STEP` from ``size`` (each at least 2 bins wider),
    ``mask`` the bins whose window of that width fits ``relative_window f`` inside the band
    ``(lo, hi)``. ``f``: the frequencies of the bins the median runs over; ``kept``: some bins
    were left out (``ignore``), so a window's extent is read from the kept bins' own
    frequencies, which then lie further apart than ``df``."""
    n = f.size
    # the widest window (Hz) wanted at each bin: relative_window f, inside the band
    want = np.minimum(relative_window * f, 2.0 * np.minimum(f - lo, hi - f))
    width = size
    while True:
        width = max(width + 2, int(round(width * _FLOOR_WIDTH_STEP)))
        width += 1 - width % 2
        if width > top:
            return
        if not kept:
            wider = want >= width * df
        else:
            h = (width - 1) // 2
            i = np.arange(n)
            inside = (i >= h) & (i + h < n)
            a, b = f[np.clip(i - h, 0, n - 1)], f[np.clip(i + h, 0, n - 1)]
            wider = (inside & (a - 0.5 * df >= lo) & (b + 0.5 * df <= hi)
                     & (b - a + df <= relative_window * f))
        if not wider.any():
            return
        yield width, wider


def widened_share(spec: Spectrum, band_hz: tuple[float, float | None] | None = None, *,
                  window_hz: float = 2.0, min_bins: int = 31,
                  relative_window: float = FLOOR_RELATIVE_WINDOW) -> float:
    """The share of the band's bins whose :func:`noise_floor` window ``relative_window``
    widens at all (0 to 1). :func:`pedsense.signal.identify.identify` uses it to choose the
    white-noise table of a fixed sensor's p-values (:func:`noise_peak_rate`)."""
    lo, hi = resolve_band(spec, band_hz)
    f = spec.frequency_hz
    in_band = (f >= lo) & (f <= hi)
    size, top = _window_bins(window_hz, min_bins, spec.bin_spacing_hz, f.size)
    first = next(_widening(f, spec.bin_spacing_hz, size, top, lo, hi, relative_window), None)
    if first is None or not in_band.any():
        return 0.0
    return float(np.mean(first[1][in_band]))


def noise_floor(spec: Spectrum, window_hz: float = 2.0, min_bins: int = 31,
                ignore: np.ndarray | None = None, *,
                relative_window: float = 0.0,
                band_hz: tuple[float, float | None] | None = None) -> np.ndarray:
    """Running median of the spectrum over ``window_hz`` (at least ``min_bins`` bins, odd),
    widened to ``relative_window`` times the frequency where that is wider (0, the default:
    not widened; :func:`pedsense.signal.identify.identify` widens it to
    :data:`FLOOR_RELATIVE_WINDOW` for a fixed sensor's record).

    A running median ignores narrow peaks (a lightly damped mode occupies a few
    bins), so it follows the broadband level that noise and the pedestrian's own
    heavily damped response produce. For a noise-only amplitude spectrum it
    equals the Rayleigh median, 1.18 sigma.

    A damped mode is not narrow: its half-power half-width is xi f. Where such a mode
    dominates a window of width W, the median over it is the mode's own level at W/4
    from its centre, so the peak can stand no more than 10 log10(1 + (W / (4 xi f))^2) dB
    over the floor, however strong it is: with W = 2 Hz, 11.4 dB at xi = 2 % and 7 Hz,
    under the 12 dB a bridge mode needs. So the window widens with the frequency, to
    ``relative_window`` f (0.5 f: 16.0 dB at 2 %, 12.6 dB at 3 %), but not beyond the analysis
    band ``band_hz`` (default :func:`resolve_band`'s, 1 Hz to 90 % of Nyquist): outside it
    the spectrum is drift or the anti-alias filter's roll-off, not the band's noise, and a
    window reaching into the roll-off would lower the floor near the band's top. The
    widened window is the widest of steps of ``_FLOOR_WIDTH_STEP`` from the ``window_hz``
    one (or ``min_bins``) that fits, so 0.4-0.5 f wide where it widens at all
    (:func:`_widening`); ``relative_window = 0`` keeps ``window_hz`` everywhere. A walker's
    record keeps it: its narrow pacing lines and their remnants are what the 2 Hz median is for.

    ``ignore`` (a boolean mask over the bins) leaves bins out of every window: the
    median runs over the remaining bins in order and each ignored bin takes the
    floor of its nearest kept neighbours (with fewer than 3 bins kept, the mask is not
    used). Bins emptied by regressing lines out of a record are not noise; left in,
    they drag a short record's median down (two lines empty 10-12 of the 31 bins of a
    short record's window, three lines up to 8 dB of floor).
    """
    if window_hz <= 0:
        raise InputError(f"noise-floor window must be positive, got {window_hz}")
    if not relative_window >= 0:
        raise InputError(f"noise-floor relative window must be 0 or more, got {relative_window}")
    amp = spec.amplitude
    keep = None
    if ignore is not None:
        mask = np.asarray(ignore)
        if mask.dtype != bool or mask.shape != amp.shape:
            raise InputError(f"ignore must be a boolean mask of the spectrum's {amp.size} bins, "
                             f"got {mask.dtype} of shape {mask.shape}")
        keep = ~mask
        if keep.all() or keep.sum() < 3:
            keep = None
        else:
            amp = amp[keep]
    size, top = _window_bins(window_hz, min_bins, spec.bin_spacing_hz, amp.size)
    floor = scipy.ndimage.median_filter(amp, size=max(size, 1), mode="nearest")
    if relative_window > 0:
        lo, hi = resolve_band(spec, band_hz)
        f = spec.frequency_hz if keep is None else spec.frequency_hz[keep]
        for width, wider in _widening(f, spec.bin_spacing_hz, size, top, lo, hi,
                                      relative_window, kept=keep is not None):
            floor = np.where(wider, scipy.ndimage.median_filter(amp, size=width, mode="nearest"),
                             floor)
    if keep is None:
        return floor
    idx = np.flatnonzero(keep)
    return np.interp(np.arange(spec.amplitude.size), idx, floor)


#: White-noise calibration of :func:`find_peaks` (Hann amplitude spectrum, running-median
#: floor, log-parabola SNR): noise peaks per independent bin with SNR >= s dB, for records of
#: T seconds, log10(rate) = c0 + c1 s + c2 s^2, rows ``(T, c0, c1, c2)``. Fitted (weighted by
#: counts, within +-10 % of the measured rates at 9-14 dB) to 2 million bins of white noise per
#: length (100 Hz, band 1-45 Hz). The tail depends on T: the running median's own scatter
#: makes it heavier than Rayleigh's, most in short records (at 12 dB: 8.5e-4 per bin at 4 s,
#: 1.6e-4 at 22 s, 3.5e-5 at 256 s). Between rows the coefficients are interpolated in log T;
#: outside 4-256 s the nearest row is used.
NOISE_PEAK_RATE_TABLE: tuple[tuple[float, float, float, float], ...] = (
    (4.0, 1.0060, -0.34223, 0.000310),
    (6.0, 0.1257, -0.12866, -0.013555),
    (8.0, -1.3491, 0.17702, -0.029728),
    (11.0, -2.1343, 0.35055, -0.039521),
    (16.0, -1.8149, 0.28026, -0.035725),
    (22.0, -2.9470, 0.53640, -0.050504),
    (32.0, -2.5867, 0.48287, -0.049321),
    (45.0, -4.1079, 0.81258, -0.067389),
    (64.0, -4.2340, 0.84788, -0.069906),
    (90.0, -4.3881, 0.89214, -0.073166),
    (128.0, -4.7437, 0.97449, -0.078077),
    (180.0, -4.5848, 0.95049, -0.077464),
    (256.0, -5.2789, 1.10205, -0.085898),
)

#: The same calibration with the widened floor (``noise_floor(relative_window=
#: FLOOR_RELATIVE_WINDOW)``, which :func:`pedsense.signal.identify.identify` uses for a fixed
#: sensor's record; Hann amplitude spectrum, log-parabola SNR): noise peaks per independent
#: bin with SNR >= s dB, for records of T seconds, log10(rate) = c0 + c1 s + c2 s^2, rows
#: ``(T, c0, c1, c2)``. Fitted (weighted by counts) to 2 million bins of white noise per
#: length (100 Hz, band 1-45 Hz; ``scripts/calibrate_noise_peaks.py --widened``), within
#: +-10 % of the measured rates where 100 or more peaks were counted (-23 % on the 85 at 6 s,
#: 14 dB). The tail depends on T as the fixed window's does (at 12 dB: 8.3e-4 per bin at 4 s,
#: 8.7e-5 at 22 s, 4.3e-5 at 256 s); the fixed 2 Hz window's table says 0.9-2.5 times these
#: rates at 12 dB (most at 11-64 s: a wider median scatters less). Between rows the coefficients are
#: interpolated in log T; outside 4-256 s the nearest row is used.
NOISE_PEAK_RATE_TABLE_WIDENED: tuple[tuple[float, float, float, float], ...] = (
    (4.0, 1.4706, -0.42489, 0.003785),
    (6.0, 0.5334, -0.18547, -0.012355),
    (8.0, -0.9287, 0.13579, -0.030665),
    (11.0, -1.5588, 0.28783, -0.040028),
    (16.0, -2.4231, 0.47697, -0.050599),
    (22.0, -2.4934, 0.49873, -0.052452),
    (32.0, -3.7973, 0.78395, -0.068064),
    (45.0, -3.8039, 0.80245, -0.070167),
    (64.0, -4.4764, 0.94701, -0.078004),
    (90.0, -4.0841, 0.86696, -0.073896),
    (128.0, -4.6797, 0.99037, -0.080453),
    (180.0, -4.1518, 0.87972, -0.074653),
    (256.0, -3.4729, 0.74965, -0.068705),
)


def noise_peak_rate(snr_db: float, duration_s: float, widened: bool = False) -> float:
    """Expected noise peaks per independent bin at ``snr_db`` or more in a ``duration_s`` record.

    White-noise calibration (:data:`NOISE_PEAK_RATE_TABLE`; with ``widened``, of SNRs over the
    widened floor, :data:`NOISE_PEAK_RATE_TABLE_WIDENED`); below 9 dB, where it was not
    fitted, the 9 dB rate is used (an upper bound there).
    """
    tab = np.asarray(NOISE_PEAK_RATE_TABLE_WIDENED if widened else NOISE_PEAK_RATE_TABLE)
    lt = np.log(np.clip(float(duration_s), tab[0, 0], tab[-1, 0]))
    c0, c1, c2 = (float(np.interp(lt, np.log(tab[:, 0]), tab[:, j])) for j in (1, 2, 3))
    s = max(float(snr_db), 9.0)
    return float(min(10.0 ** (c0 + c1 * s + c2 * s * s), 1.0))


def false_alarm_probability(snr_db: float, n_bins: float, duration_s: float,
                            widened: bool = False) -> float:
    """Probability that noise alone puts a peak of ``snr_db`` or more somewhere in ``n_bins`` bins.

    ``n_bins`` counts independent bins (band width times the record length
    ``duration_s``). Poisson in the calibrated :func:`noise_peak_rate`:
    ``1 - exp(-rate * n_bins)``. It judges a peak against white noise at the local floor
    only; a walker's record has other structure, and there a weak mode is wrong more
    often than this says (docs/identification.md, "Noise p-value"). NaN SNR gives 1.
    ``widened``: the SNR is over the widened floor (``noise_floor(relative_window=...)``).
    """
    if np.isnan(snr_db):
        return 1.0
    if not np.isfinite(snr_db):
        return 1.0 if snr_db < 0 else 0.0
    return float(-np.expm1(-noise_peak_rate(snr_db, duration_s, widened) * max(float(n_bins), 0.0)))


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
        floor = noise_floor(spec, floor_window_hz, band_hz=(lo, hi))
    db = _db(spec, spec.amplitude)
    idx, props = scipy.signal.find_peaks(db, prominence=min_prominence_db)
    f = spec.frequency_hz
    tiny = np.finfo(float).tiny
    prom = props["prominences"]
    ratio = spec.amplitude[idx] / np.maximum(floor[idx], tiny)
    snr = ratio if spec.kind == "amplitude" else np.sqrt(ratio)
    with np.errstate(divide="ignore"):
        keep = (lo <= f[idx]) & (f[idx] <= hi) & ~(20.0 * np.log10(snr) < min_snr_db)
    idx, prom = idx[keep], prom[keep]
    fs, amps, uncs, _ = log_parabola_many(spec, idx, floor)
    fl = np.maximum(floor[idx], tiny)
    snr_i = amps / fl if spec.kind == "amplitude" else np.sqrt(amps / fl)
    return [
        Peak(
            frequency_hz=float(fs[j]),
            amplitude=float(amps[j]),
            snr=float(snr_i[j]),
            label="unknown",
            uncertainty_hz=float(uncs[j]),
            prominence_db=float(prom[j]),
            bin_frequency_hz=float(f[idx[j]]),
        )
        for j in range(idx.size)
    ]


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
    # only candidates within reach can dominate: |f_p - f_q| <= max_bins * max(res, rel f_q),
    # so f_q lies in [min(f_p - B res, f_p / (1 + B rel)), max(f_p + B res, f_p / (1 - B rel))]
    # (B = max_bins); searched in the candidates sorted by frequency, compiled, stopping at the
    # first dominating neighbour (a 5 kHz, 2 min record has 23 000 peaks: skirt_peaks took 58 s
    # over all pairs, 4.9 s with the window alone; 10 min at 5 kHz, 58 000 peaks: 8.9 s with
    # the window searched per peak in numpy, a fraction of a second compiled)
    if not peaks or not candidates:
        return set()
    order = np.array(sorted(candidates, key=lambda j: peaks[j].frequency_hz), dtype=np.int64)
    cand_f = np.array([peaks[j].frequency_hz for j in order], dtype=float)
    cand_a = np.array([peaks[j].amplitude for j in order], dtype=float)
    hits = _skirt_hits(
        np.array([p.frequency_hz for p in peaks], dtype=float),
        np.array([p.amplitude for p in peaks], dtype=float),
        order, cand_f, cand_a, np.maximum(resolution_hz, relative_width * cand_f),
        float(resolution_hz), float(core_bins), float(slope_db_per_bin), float(max_bins),
        float(max_bins * relative_width))
    return {int(i) for i in np.flatnonzero(hits)}


@njit(cache=True, error_model="numpy")
def _skirt_hits(f: np.ndarray, amp: np.ndarray, order: np.ndarray, cand_f: np.ndarray,
                cand_a: np.ndarray, cand_unit: np.ndarray, resolution_hz: float,
                core_bins: float, slope_db_per_bin: float, max_bins: float,
                reach_rel: float) -> np.ndarray:  # pragma: no cover - compiled
    """:func:`skirt_peaks`' rule for every peak (frequencies ``f``, amplitudes ``amp``)
    against the candidates (indices ``order`` into the peaks, sorted by frequency ``cand_f``;
    amplitudes ``cand_a``; distance units ``cand_unit``): True where one dominates."""
    out = np.zeros(f.size, dtype=np.bool_)
    for i in range(f.size):
        fi = f[i]
        lo_f = min(fi - max_bins * resolution_hz, fi / (1.0 + reach_rel)) * (1.0 - 1e-9)
        hi_f = (max(fi + max_bins * resolution_hz, fi / (1.0 - reach_rel)) * (1.0 + 1e-9)
                if reach_rel < 1.0 else np.inf)
        lo = np.searchsorted(cand_f, lo_f, side="left")
        hi = np.searchsorted(cand_f, hi_f, side="right")
        for j in range(lo, hi):
            a = cand_a[j]
            if not (a > amp[i]) or order[j] == i:
                continue
            d = abs(fi - cand_f[j]) / cand_unit[j]
            if d > max_bins:
                continue
            if d <= core_bins or 20.0 * np.log10(a / amp[i]) >= slope_db_per_bin * (d - core_bins):
                out[i] = True
                break
    return out
