"""Frequencies per time window, a baseline, and flags when a mode leaves its baseline band.

* :func:`time_windows` cuts a time range into day / week / custom windows (UTC).
* :func:`track` computes the consensus (:func:`pedsense.crowd.consensus`) of each
  window's recordings, the consensus of a *baseline* period, and compares every
  window's modes with the baseline modes.

A window's mode is **flagged** when its shift from the baseline is both
statistically significant and practically relevant:

    |f_w - f_0| > k * sigma    and    |f_w - f_0| > threshold_pct / 100 * f_0,

with ``sigma^2 = se_w^2 + se_0^2 + s_x^2``: ``se_w`` and ``se_0`` the standard
errors of the window's and the baseline's consensus (their CI half-widths /
1.96), and ``s_x^2`` the *excess* scatter of the baseline windows' consensus
frequencies over what their own standard errors explain (variance minus mean
squared standard error, floored at 0; needs three baseline windows), which
absorbs environmental variability such as temperature. The band reported is
``f_0 +- max(k sigma, threshold)``. Each flag carries its evidence: the window,
the mode, both frequencies, the shift, and the supporting recording ids.
A window's mode is matched to the baseline mode nearest to it, if within ``match_rel``
(20 %: a 5 % drop, a 10 % loss of the whole span's stiffness, was reported as a missing
mode and never flagged until 2026-12-22, when this was 5 %). Each comparison
has a ``status``:

* ``"compared"``: a window mode matched, flagged or not;
* ``"not found"``: no window mode matched this baseline mode (absence of votes is not a
  shift, so no flag, but it is said);
* ``"too few recordings"``: the window has fewer than ``min_window_recordings`` recordings
  (5) and is not compared.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from datetime import UTC, datetime, timedelta
from typing import Any

import numpy as np

from pedsense.crowd.aggregate import Z95, Consensus, CrowdMode, CrowdPeaks, consensus
from pedsense.errors import InputError


@dataclass(frozen=True)
class Window:
    """A half-open UTC interval ``[start, end)``."""

    start: datetime
    end: datetime

    def to_dict(self) -> dict[str, str]:
        return {"start": self.start.isoformat(), "end": self.end.isoformat()}


#: Shortest custom window (a crowd needs crossings in each) and longest (about 100 years).
MIN_WINDOW_HOURS = 1.0
MIN_WINDOW_DAYS = MIN_WINDOW_HOURS / 24.0
MAX_WINDOW_DAYS = 36_525.0


def check_flag_settings(k_sigma: float, threshold_pct: float) -> None:
    """One-line error unless k_sigma > 0 and threshold_pct >= 0 are finite numbers."""
    if not (np.isfinite(k_sigma) and k_sigma > 0) or not (np.isfinite(threshold_pct)
                                                         and threshold_pct >= 0):
        raise InputError(f"k_sigma must be a positive number and threshold_pct a number >= 0, "
                         f"got {k_sigma} and {threshold_pct}")


def parse_scheme(scheme: str | float | timedelta) -> tuple[str, timedelta]:
    """``"day"``, ``"week"``, a number of days (``"3"``, ``2.5``) or a timedelta -> (name, length)."""
    if isinstance(scheme, timedelta):
        if scheme <= timedelta(0):
            raise InputError("window length must be positive")
        return "custom", scheme
    if isinstance(scheme, str):
        s = scheme.strip().lower()
        if s in ("day", "daily"):
            return "day", timedelta(days=1)
        if s in ("week", "weekly"):
            return "week", timedelta(days=7)
        try:
            days = float(s)
        except ValueError:
            raise InputError(
                f"window must be 'day', 'week' or a number of days, got {scheme!r}"
            ) from None
    else:
        days = float(scheme)
    if not np.isfinite(days) or days <= 0:
        raise InputError(f"window length must be a positive number of days, got {scheme!r}")
    if not MIN_WINDOW_DAYS <= days <= MAX_WINDOW_DAYS:
        raise InputError(f"window length must be between {MIN_WINDOW_HOURS:g} hour and "
                         f"{MAX_WINDOW_DAYS:g} days, got {scheme!r} days")
    return "custom", timedelta(days=days)


def _floor(t: datetime, name: str) -> datetime:
    t = t.astimezone(UTC)
    day = datetime(t.year, t.month, t.day, tzinfo=UTC)
    if name == "week":
        return day - timedelta(days=day.weekday())
    return day


def time_windows(
    first: datetime, last: datetime, scheme: str | float | timedelta = "week"
) -> list[Window]:
    """Consecutive windows covering ``[first, last]``: days from midnight UTC, weeks from
    Monday 00:00 UTC, custom lengths from midnight UTC of ``first``'s day."""
    name, length = parse_scheme(scheme)
    start = _floor(first, name)
    out = []
    t = start
    while t <= last.astimezone(UTC):
        out.append(Window(t, t + length))
        t = t + length
    return out


def _dt64(t: datetime) -> np.datetime64:
    return np.datetime64(t.astimezone(UTC).replace(tzinfo=None), "us")


def _to_datetime(x: np.datetime64) -> datetime:
    us = int(x.astype("datetime64[us]").astype(np.int64))
    return datetime(1970, 1, 1, tzinfo=UTC) + timedelta(microseconds=us)


#: How far (relative) a window's mode may lie from the baseline mode it is compared with.
MATCH_REL = 0.2
#: A window mode matched the baseline mode (flagged or not).
COMPARED = "compared"
#: No window mode matched the baseline mode.
NOT_FOUND = "not found"
#: The window has too few recordings to be compared.
TOO_FEW = "too few recordings"


@dataclass(frozen=True)
class ModeComparison:
    """One baseline mode in one window; ``status`` is :data:`COMPARED`, :data:`NOT_FOUND` or
    :data:`TOO_FEW` (``frequency_hz`` is ``None`` for the last two)."""

    baseline_hz: float
    frequency_hz: float | None
    shift_pct: float | None
    z: float | None
    band_hz: tuple[float, float]
    flagged: bool
    support: int
    recording_ids: tuple[int, ...] = ()
    status: str = COMPARED

    def to_dict(self) -> dict[str, Any]:
        return {
            "baseline_hz": self.baseline_hz, "frequency_hz": self.frequency_hz,
            "shift_pct": self.shift_pct, "z": self.z, "band_hz": list(self.band_hz),
            "flagged": self.flagged, "support": self.support,
            "missing": self.frequency_hz is None, "status": self.status,
        }


@dataclass(frozen=True)
class WindowResult:
    """The consensus of one window and its comparison with the baseline.

    ``n_recordings``: the window's recordings; ``consensus``: their :class:`Consensus`;
    ``comparisons``: one :class:`ModeComparison` per baseline mode, in the baseline's order;
    ``in_baseline``: whether the window is part of the baseline period.
    """

    window: Window
    n_recordings: int
    consensus: Consensus
    comparisons: tuple[ModeComparison, ...]
    in_baseline: bool

    def to_dict(self) -> dict[str, Any]:
        return {
            **self.window.to_dict(), "n_recordings": self.n_recordings,
            "in_baseline": self.in_baseline,
            "modes": [m.to_dict(evidence=False) for m in self.consensus.modes],
            "comparisons": [c.to_dict() for c in self.comparisons],
        }


@dataclass(frozen=True)
class Flag:
    """A mode that left its baseline band in a window, with the evidence.

    Attributes
    ----------
    window
        The window (UTC, ``[start, end)``) in which the mode left its band.
    mode_index
        Which baseline mode, 0-based in ascending frequency (``to_dict()`` and
        :attr:`message` count from 1: ``"mode": 1`` is ``mode_index == 0``).
    baseline_hz, frequency_hz
        The mode's baseline frequency and the window's, Hz.
    shift_pct
        ``100 (frequency_hz / baseline_hz - 1)``, signed.
    z
        The shift in units of its sigma (module docstring).
    band_hz
        The baseline band it left, ``baseline_hz -+ max(k sigma, threshold)``.
    support, recording_ids
        How many of the window's recordings voted for the mode, and which.
    n_recordings
        How many recordings the window holds (``None`` when not given): a flag that 2 of a
        window's 9 recordings support is weaker evidence than one that 9 of 9 support.
    """

    window: Window
    mode_index: int
    baseline_hz: float
    frequency_hz: float
    shift_pct: float
    z: float
    band_hz: tuple[float, float]
    support: int
    recording_ids: tuple[int, ...]
    n_recordings: int | None = None

    @property
    def message(self) -> str:
        """One line for people: the mode (counted from 1), both frequencies, shift and band,
        and how many of the window's recordings support it."""
        of = f" of {self.n_recordings}" if self.n_recordings is not None else ""
        return (f"mode {self.mode_index + 1} at {self.frequency_hz:.4f} Hz in the window from "
                f"{self.window.start.date()} is {self.shift_pct:+.2f} % off its baseline "
                f"{self.baseline_hz:.4f} Hz (band {self.band_hz[0]:.4f}-{self.band_hz[1]:.4f} Hz, "
                f"z = {self.z:+.1f}, {self.support}{of} recordings)")

    def to_dict(self) -> dict[str, Any]:
        return {
            "window": self.window.to_dict(), "mode": self.mode_index + 1,
            "baseline_hz": self.baseline_hz, "frequency_hz": self.frequency_hz,
            "shift_pct": self.shift_pct, "z": self.z, "band_hz": list(self.band_hz),
            "support": self.support, "recording_ids": list(self.recording_ids),
            "n_recordings": self.n_recordings, "message": self.message,
        }


@dataclass(frozen=True)
class Tracking:
    """Everything :func:`track` found.

    ``scheme``: the windowing (``"day"``, ``"week"`` or a length); ``baseline_window``: the
    baseline period (``None`` without one); ``baseline``: its :class:`Consensus`, whose modes
    every window is compared with; ``windows``: one :class:`WindowResult` per window with
    data, in time order; ``flags``: every :class:`Flag` raised; ``params``: the settings used.
    """

    scheme: str
    baseline_window: Window | None
    baseline: Consensus
    windows: tuple[WindowResult, ...]
    flags: tuple[Flag, ...]
    params: dict[str, Any] = field(default_factory=dict)

    def to_dict(self) -> dict[str, Any]:
        return {
            "scheme": self.scheme,
            "baseline": {
                "window": None if self.baseline_window is None else self.baseline_window.to_dict(),
                **self.baseline.to_dict(evidence=False),
            },
            "windows": [w.to_dict() for w in self.windows],
            "flags": [f.to_dict() for f in self.flags],
            "params": dict(self.params),
        }


def _se(mode: CrowdMode) -> float:
    return 0.5 * (mode.ci_hz[1] - mode.ci_hz[0]) / Z95


def _matching(cons: Consensus, base_hz: np.ndarray, j: int, match_rel: float) -> CrowdMode | None:
    """The window mode compared with baseline mode ``j``: of the window's modes whose nearest
    baseline mode (in log frequency) is ``j`` and that lie within ``match_rel`` of it, the
    nearest; ``None`` if there is none."""
    f0 = base_hz[j]
    best: CrowdMode | None = None
    for m in cons.modes:
        if abs(m.frequency_hz - f0) > match_rel * f0:
            continue
        if int(np.argmin(np.abs(np.log(m.frequency_hz / base_hz)))) != j:
            continue
        if best is None or abs(m.frequency_hz - f0) < abs(best.frequency_hz - f0):
            best = m
    return best


def track(
    peaks: CrowdPeaks | Any,
    *,
    scheme: str | float | timedelta = "week",
    baseline: tuple[datetime, datetime] | int | None = None,
    k_sigma: float = 3.0,
    threshold_pct: float = 0.5,
    min_window_recordings: int = 5,
    match_rel: float = MATCH_REL,
    **consensus_kwargs: Any,
) -> Tracking:
    """Per-window consensus of a bridge's recordings, a baseline, and change flags.

    Parameters
    ----------
    peaks
        :class:`CrowdPeaks` (or a store ``PeaksFrame``) with ``start_time``; each
        recording's start time is that of its peaks. Recordings without peaks still count
        in ``n_recordings`` through ``recording_start_time`` where the frame has it (a
        store's ``PeaksFrame``, or ``CrowdPeaks.from_identifications(...,
        start_times=...)`` for in-memory identifications).
    scheme
        ``"day"``, ``"week"`` or a number of days.
    baseline
        ``(start, end)`` of the baseline period, or the number of leading windows
        (with data) that form it; default: the first 4 windows with data, or
        all but the last if there are fewer.
    k_sigma, threshold_pct
        A shift is flagged when it exceeds both ``k_sigma`` sigma and ``threshold_pct`` %.
    min_window_recordings
        Windows with fewer recordings are reported but not compared (status
        ``"too few recordings"``).
    match_rel
        A window's mode is compared with the baseline mode nearest to it if within this
        relative distance (20 %: a 36 % loss of stiffness; the modes of a beam lie 4x apart).
        Of the window modes that match one baseline mode, the nearest is compared.
    consensus_kwargs
        Passed to :func:`consensus` (``top_k``, ``min_fraction``, ``estimator``, ...).
        The default one-sided likelihood also steadies the windows: in the damage
        demonstration (40 crossings per week, seeds 0-3) the control weeks' f_b1
        moved by at most 0.22 % from the baseline with it and by up to 0.76 % with
        the trimmed mean, and the 10 % EI loss was flagged on 4 seeds of 4 (trimmed
        mean: 3 of 4).
    """
    rec_start = getattr(peaks, "recording_start_time", None)
    rec_ids_all = getattr(peaks, "recordings", None)
    if not isinstance(peaks, CrowdPeaks):
        peaks = CrowdPeaks.from_frame(peaks)
    if peaks.start_time is None:
        raise InputError("tracking needs the recordings' start times")
    check_flag_settings(k_sigma, threshold_pct)
    name, _ = parse_scheme(scheme)
    # one start time per recording
    if rec_start is not None and rec_ids_all is not None and len(rec_start) == len(rec_ids_all):
        rid = np.asarray(rec_ids_all, dtype=np.int64)
        rst = np.asarray(rec_start).astype("datetime64[us]")
    else:
        rid, first = np.unique(peaks.recording_id, return_index=True)
        rst = peaks.start_time[first].astype("datetime64[us]")
    params = {"scheme": name, "k_sigma": k_sigma, "threshold_pct": threshold_pct,
              "match_rel": match_rel,
              "min_window_recordings": min_window_recordings, **consensus_kwargs}
    if rid.size == 0:
        return Tracking(name, None, Consensus((), 0, 0.0), (), (), params)
    wins = time_windows(_to_datetime(rst.min()), _to_datetime(rst.max()), scheme)
    edges = np.array([_dt64(w.start) for w in wins] + [_dt64(wins[-1].end)])
    wi = np.searchsorted(edges, rst, side="right") - 1
    counts = np.bincount(wi, minlength=len(wins))
    with_data = [i for i in range(len(wins)) if counts[i] > 0]

    if baseline is None:
        nb = 4 if len(with_data) > 4 else max(1, len(with_data) - 1)
        baseline = nb
    if isinstance(baseline, int):
        if baseline < 1:
            raise InputError("baseline must span at least one window")
        chosen = with_data[:baseline]
        b_start, b_end = wins[chosen[0]].start, wins[chosen[-1]].end
    else:
        b_start, b_end = baseline
        if b_start.tzinfo is None or b_end.tzinfo is None:
            raise InputError("baseline start/end need a time zone")
        if b_end <= b_start:
            raise InputError("baseline end must be after its start")
    in_base = (rst >= _dt64(b_start)) & (rst < _dt64(b_end))
    base_cons = consensus(peaks.restrict(rid[in_base]), **consensus_kwargs)
    base_window = Window(b_start.astimezone(UTC), b_end.astimezone(UTC))

    results: list[WindowResult] = []
    for i in with_data:
        sel = rid[wi == i]
        cons = consensus(peaks.restrict(sel), **consensus_kwargs)
        w_in_base = bool(_dt64(wins[i].start) >= _dt64(b_start) and _dt64(wins[i].end) <= _dt64(b_end))
        results.append(WindowResult(wins[i], int(sel.size), cons, (), w_in_base))

    # excess scatter of the baseline windows' consensus per baseline mode
    match = max(2 * base_cons.tolerance_rel, match_rel)
    base_hz = np.array([bm.frequency_hz for bm in base_cons.modes], dtype=float)
    s_b = []
    for j, _bm in enumerate(base_cons.modes):
        ms = [m for r in results if r.in_baseline and r.n_recordings >= min_window_recordings
              for m in [_matching(r.consensus, base_hz, j, match)] if m is not None]
        if len(ms) >= 3:
            var = float(np.var([m.frequency_hz for m in ms], ddof=1))
            s_b.append(float(np.sqrt(max(0.0, var - np.mean([_se(m) ** 2 for m in ms])))))
        else:
            s_b.append(0.0)

    flags: list[Flag] = []
    final: list[WindowResult] = []
    for r in results:
        comps = []
        for j, bm in enumerate(base_cons.modes):
            f0 = bm.frequency_hz
            thr = threshold_pct / 100.0 * f0
            enough = r.n_recordings >= min_window_recordings
            m = _matching(r.consensus, base_hz, j, match) if enough else None
            if m is None:
                sig = float(np.hypot(s_b[j], _se(bm)))
                half = max(k_sigma * sig, thr)
                comps.append(ModeComparison(f0, None, None, None, (f0 - half, f0 + half), False, 0,
                                            status=NOT_FOUND if enough else TOO_FEW))
                continue
            sig = float(np.sqrt(s_b[j] ** 2 + _se(m) ** 2 + _se(bm) ** 2))
            half = max(k_sigma * sig, thr)
            d = m.frequency_hz - f0
            z = d / sig if sig > 0 else float("inf") * np.sign(d)
            flagged = (not r.in_baseline) and abs(d) > half
            c = ModeComparison(f0, m.frequency_hz, 100.0 * d / f0, float(z), (f0 - half, f0 + half),
                               flagged, m.support, m.recording_ids)
            comps.append(c)
            if flagged:
                flags.append(Flag(r.window, j, f0, m.frequency_hz, 100.0 * d / f0, float(z),
                                  (f0 - half, f0 + half), m.support, m.recording_ids,
                                  r.n_recordings))
        final.append(WindowResult(r.window, r.n_recordings, r.consensus, tuple(comps), r.in_baseline))
    return Tracking(name, base_window, base_cons, tuple(final), tuple(flags), params)
