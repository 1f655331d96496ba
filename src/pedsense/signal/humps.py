"""Camel humps: a moving sensor sees mode n as two peaks f_n -+ n v / (2L) around a trough (paper §3.4).

A sensor moving at speed v over a simply supported span L records mode n as
``sin(n pi v t / L) cos(2 pi f_n t)``, i.e. two lines at ``f_n -+ n v/(2L)``
of opposite sign, separated by ``n v / L``. The bridge frequency is the midpoint
of the pair; :func:`pedsense.signal.identify` refines it with a split single-mode
fit (:func:`pedsense.signal.interpolate.fit_mode`) where the humps are
random-response clusters. For a single crossing recorded from entry to exit the record
length is T = L/v, so the separation is n bins exactly: mode 1's split (one bin)
is unresolved under a Hann window and it shows as one peak; modes >= 2 show the
humps (GUIDE.md §4).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pedsense.signal.types import Peak, Spectrum


@dataclass(frozen=True)
class HumpPair:
    """Two peaks taken as the camel humps of one mode; ``order`` is n when it could be inferred.

    ``split_unit_hz`` is the v/L (or 1/T) the pair was matched against: the humps are expected
    at the mode's frequency -+ ``order * split_unit_hz / 2``.
    """

    left: Peak
    right: Peak
    order: int | None
    trough_depth_db: float
    split_unit_hz: float = 0.0

    @property
    def midpoint_hz(self) -> float:
        return 0.5 * (self.left.frequency_hz + self.right.frequency_hz)

    @property
    def uncertainty_hz(self) -> float:
        return 0.5 * float(np.hypot(self.left.uncertainty_hz, self.right.uncertainty_hz))


def _trough_depth_db(spec: Spectrum, left: Peak, right: Peak) -> float:
    """How far (dB) the lowest bin strictly between the two peak bins lies below the smaller peak."""
    f = spec.frequency_hz
    i = int(np.searchsorted(f, left.bin_frequency_hz))
    j = int(np.searchsorted(f, right.bin_frequency_hz))
    if j - i < 2:
        return 0.0
    tiny = np.finfo(float).tiny
    lo = float(np.min(spec.amplitude[i + 1:j]))
    smaller = min(spec.amplitude[i], spec.amplitude[j])
    factor = 20.0 if spec.kind == "amplitude" else 10.0
    return float(factor * np.log10(max(smaller, tiny) / max(lo, tiny)))


def _order(n_real: float, min_order: int, max_order: int, tol: float) -> int | None:
    """Mode order n for a separation of ``n_real`` split units, or ``None``.

    Under a Hann window the two opposite-sign lines of mode 2 (two bins apart in a
    whole-record crossing) interfere and their apparent peaks sit 2.3-2.8 bins
    apart (measured), so n = 2 accepts 1.85-2.9; higher orders are resolved and
    their separation is n to n + 0.05 bin (accepted: n - 0.15 to n + ``tol``).
    """
    if min_order <= 2 <= max_order and 1.85 <= n_real < 2.9:
        return 2
    n = int(round(n_real))
    if n >= 3 and min_order <= n <= max_order and n - 0.15 <= n_real <= n + tol:
        return n
    return None


#: White-noise calibration of hump pairs (:func:`find_hump_pairs` on the peaks of
#: :func:`pedsense.signal.peaks.find_peaks`, split unit 1/T): pairs per independent bin whose
#: weaker hump has at least :data:`PAIR_CALIBRATED_WEAKER_DB` and whose two SNRs (dB) sum to
#: s or more, for records of T seconds: log10(rate) = c0 + c1 s + c2 s^2, rows
#: ``(T, c0, c1, c2)``. Fitted (weighted by counts) to 10 million bins of white noise per
#: length (100 Hz, band 1-45 Hz), within +-10 % of the measured rates at s = 18-23 dB
#: (+-25 % where fewer than 20 pairs were counted). Two humps of 8.8 and 10.4 dB in a 24 s
#: record: 1.7e-4 per bin, p = 0.16 over the 1 056 bins of a 1-45 Hz band, where the weaker
#: hump alone, as a lone peak, gave p = 1. Re-measured by ``scripts/calibrate_pair_noise.py``.
PAIR_NOISE_RATE_TABLE: tuple[tuple[float, float, float, float], ...] = (
    (4.0, -1.0293, -0.05477, -0.003585),
    (6.0, -2.4862, 0.13235, -0.009935),
    (8.0, -2.3007, 0.13573, -0.010799),
    (11.0, -4.3594, 0.35157, -0.016494),
    (16.0, -4.1992, 0.32904, -0.015798),
    (22.0, -6.6238, 0.61138, -0.024072),
    (32.0, -5.2527, 0.47668, -0.020967),
    (45.0, -8.6791, 0.84792, -0.031115),
    (64.0, -8.9944, 0.91347, -0.033943),
    (90.0, -9.8599, 1.01601, -0.037067),
)
#: The weaker hump's SNR the pair calibration counts from: ``identify``'s default gate
#: (min_peak_snr_db 6 dB + 2 dB). A weaker hump below it gets no calibrated p-value.
PAIR_CALIBRATED_WEAKER_DB = 8.0
#: Lowest SNR sum of the calibration (8 dB + 10 dB); below it the rate at 18 dB is used.
_PAIR_MIN_SUM_DB = 18.0


def pair_noise_rate(weaker_db: float, stronger_db: float, duration_s: float) -> float:
    """Expected white-noise hump pairs per independent bin at least this strong.

    "At least this strong": a weaker hump of :data:`PAIR_CALIBRATED_WEAKER_DB` or more and an
    SNR sum of ``weaker_db + stronger_db`` or more (:data:`PAIR_NOISE_RATE_TABLE`). Each row's
    fitted log-rate is interpolated in log T (rows' coefficients trade off against each other,
    their predictions do not); outside 4-90 s the nearest row is used. NaN gives 1.
    """
    if np.isnan(weaker_db) or np.isnan(stronger_db) or weaker_db < PAIR_CALIBRATED_WEAKER_DB:
        return 1.0
    s = max(float(weaker_db) + float(stronger_db), _PAIR_MIN_SUM_DB)
    tab = np.asarray(PAIR_NOISE_RATE_TABLE)
    log_rate = tab[:, 1] + tab[:, 2] * s + tab[:, 3] * s * s
    lt = np.log(np.clip(float(duration_s), tab[0, 0], tab[-1, 0]))
    return float(min(10.0 ** np.interp(lt, np.log(tab[:, 0]), log_rate), 1.0))


def pair_false_alarm_probability(pair: HumpPair, n_bins: float, duration_s: float) -> float:
    """Probability that white noise alone makes a hump pair at least as strong as ``pair``.

    Poisson in :func:`pair_noise_rate` over ``n_bins`` independent bins of a ``duration_s``
    record: ``1 - exp(-rate * n_bins)``. Calibrated with the split unit 1/T (a whole-record
    crossing); a wider split unit (speed and span given, v/L > 1/T) widens every order's
    window in bins, and the rate is scaled up by ``v T / L`` (a narrower one is not scaled
    down). It is the honest counterpart of a lone peak's
    :func:`pedsense.signal.peaks.false_alarm_probability`: two weak peaks at the right
    spacing are much less likely than either alone, so the weaker hump's lone-peak p-value
    (the earlier rule) said 1 for pairs that noise makes in one record in five.
    """
    weaker = min(pair.left.snr_db, pair.right.snr_db)
    stronger = max(pair.left.snr_db, pair.right.snr_db)
    if not np.isfinite(weaker + stronger):
        return 0.0 if weaker == np.inf else 1.0
    scale = max(1.0, pair.split_unit_hz * float(duration_s)) if pair.split_unit_hz > 0 else 1.0
    rate = pair_noise_rate(weaker, stronger, duration_s)
    return float(-np.expm1(-min(rate * scale, 1.0) * max(float(n_bins), 0.0)))


def find_hump_pairs(
    spec: Spectrum,
    peaks: list[Peak],
    *,
    speed_mps: float | None = None,
    span_m: float | None = None,
    crossing_s: float | None = None,
    min_order: int = 2,
    max_order: int = 8,
    order_tolerance: float = 0.3,
    max_level_difference_db: float = 6.0,
    min_trough_db: float = 3.0,
) -> list[HumpPair]:
    """Pairs of neighbouring ``peaks`` that look like the two humps of one mode.

    The split unit ``s1 = v / L`` comes from ``speed_mps`` and ``span_m`` when
    both are given, else from ``1 / crossing_s`` (the caller's estimate of the
    time spent on the span; a whole-record crossing gives the record length).
    Two neighbouring peaks (no other peak between them) are a pair when their
    separation is ``n * s1`` within ``order_tolerance`` for an integer n in
    ``[min_order, max_order]`` (n = 2 from 1.85 to below 2.9 s1, see :func:`_order`), their levels differ by at most
    ``max_level_difference_db`` and the spectrum dips at least ``min_trough_db``
    between them. Pairs do not share peaks; stronger pairs win.
    """
    if speed_mps is not None and span_m is not None and speed_mps > 0 and span_m > 0:
        s1 = speed_mps / span_m
    elif crossing_s is not None and crossing_s > 0:
        s1 = 1.0 / crossing_s
    else:
        return []
    ps = sorted(peaks, key=lambda p: p.frequency_hz)
    factor = 20.0 if spec.kind == "amplitude" else 10.0
    cands: list[HumpPair] = []
    for a, b in zip(ps[:-1], ps[1:], strict=True):
        sep = b.frequency_hz - a.frequency_hz
        if sep < 1.5 * spec.resolution_hz:
            continue
        n = _order(sep / s1, min_order, max_order, order_tolerance)
        if n is None:
            continue
        level = abs(factor * np.log10(a.amplitude / b.amplitude))
        if level > max_level_difference_db:
            continue
        depth = _trough_depth_db(spec, a, b)
        if depth < min_trough_db:
            continue
        cands.append(HumpPair(left=a, right=b, order=n, trough_depth_db=depth, split_unit_hz=s1))
    cands.sort(key=lambda h: -min(h.left.snr, h.right.snr))
    used: set[int] = set()
    out: list[HumpPair] = []
    for h in cands:
        ids = {id(h.left), id(h.right)}
        if ids & used:
            continue
        used |= ids
        out.append(h)
    return sorted(out, key=lambda h: h.midpoint_hz)
