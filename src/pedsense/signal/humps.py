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

    @property
    def separation_hz(self) -> float:
        return self.right.frequency_hz - self.left.frequency_hz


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
    ``[min_order, max_order]`` (n = 2 up to 2.95 s1, see :func:`_order`), their levels differ by at most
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
