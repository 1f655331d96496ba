"""Consensus frequencies of one bridge from many recordings' peaks: vote, do not average.

Method (docs/crowdsensing.md):

1. **Candidates.** From each recording take its top-``K`` (8) non-pacing peaks:
   identified bridge modes first (label ``mode``/``bridge``), then the strongest
   unlabelled peaks (``unknown``) by SNR. Pacing harmonics, pedestrian body
   resonances and single camel humps never vote (the hump pair's midpoint is
   already a ``mode``).
2. **Vote.** Candidates are binned in log-frequency; a running window of
   half-width ``tol`` (relative; 3 x the median relative peak uncertainty,
   0.6-3 %) counts the votes around every bin. Local maxima of that count, at
   least ``2 tol`` apart, seed the clusters. Each cluster is then recentred on
   its members' median and its window adapted to 4 robust sigmas of its members
   (at most 3 %, at most half-way to the next cluster); clusters whose windows
   overlap are merged. Each recording casts at most one vote per cluster (its
   identified mode, else its strongest peak). A cluster is a mode when at least
   ``max(min_support, min_fraction * n_recordings)`` recordings vote for it
   *within ``tol`` of one point of its window*, and at least ``min_mode_fraction`` (10 %)
   of the recordings identified it as a mode (a cluster of unclassified peaks only is
   noise that lined up). A cluster that reaches that count only with modes weaker than
   a single record's threshold (``strong_mode_snr_db``, 12 dB; crowd records are identified
   at 10 dB, :data:`CROWD_IDENTIFY_OPTIONS`) must also beat chance: the candidates within
   +-0.2 in log frequency (-18 % / +22 %) of it, outside its window, give a local
   density, and the chance that the densest ``2 tol`` window of a Poisson field of that
   density over the candidates' range holds its count (a scan statistic, Naus'
   approximation: :func:`_beats_coincidence`) must be below ``coincidence_alpha`` (0.3). Pacing harmonics wander with each person's pace,
   so they do not pile up; bridge modes do.
3. **Refine.** The mode frequency is the maximum-likelihood value of a model
   that knows what added mass does (``estimator="one-sided"``, the default;
   :mod:`pedsense.crowd.onesided`): walkers' recordings (declared ``walking``,
   else with a ``pacing`` peak) read the mode lowered only by the walking body's
   small expected shift, the others (people
   standing or jumping at one spot) read it lowered by an unknown positive
   shift, so theirs are soft lower bounds. Its CI is the profile-likelihood
   interval. ``"trimmed-mean"`` (the weighted mean of the members within 2.5
   robust sigmas of their weighted median; weights ``1/(u^2 + u_floor^2)``) and
   ``"median"`` serve recordings without added mass or already corrected for it;
   with them, where at least three walkers support a mode below 9 Hz, only they
   refine it (``prefer_walkers``). The spread is the scaled MAD, and the
   supporting recording ids are kept as evidence.
4. **Coupled splits.** A mode at most 5 % below the next kept one, which at least three
   walkers or deck sensors identified as a mode while at most a third as many identified
   the lower one, is dropped: people standing or jumping near their body's resonance (5.7 Hz) split
   f_b1 into two coupled modes, and only their records show the lower one.

Everything is vectorised (sorting, ``searchsorted``, ``bincount``, ``reduceat``);
the only Python loops run over clusters, never over peaks: 100 000 recordings
(1.6 million peaks) vote in about 1.0 s (``benchmarks/bench_crowd.py``, 2026-12-22).
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from datetime import UTC, datetime
from types import MappingProxyType
from typing import Any, NamedTuple, Protocol

import numpy as np

from pedsense.crowd.onesided import (
    FIXED_SHIFT_SCALE_REL,
    OUTLIER_FRACTION,
    WALKER_SHIFT_SCALE_REL,
    WALKER_T_DOF,
    one_sided_ml,
)
from pedsense.errors import InputError

#: Options of :func:`pedsense.signal.identify` for a record that is one voice among many
#: (``pedsense ingest``, ``validate --crowd``, the damage demonstration); a caller's own
#: options override them. A bridge mode needs 10 dB instead of a single record's 12 dB: a
#: weak true mode gains a vote and its fitted centre, and the noise "modes" that come with it
#: are left to the vote's coincidence test (:func:`consensus`, ``coincidence_alpha``;
#: docs/crowdsensing.md, section 1).
CROWD_IDENTIFY_OPTIONS: Mapping[str, Any] = MappingProxyType({"min_bridge_snr_db": 10.0})
#: ``pedsense ingest --quick``: no random-response cluster fit and no resonant-line fit, the
#: two costly steps of :func:`pedsense.signal.identify` (log-parabola peaks only).
QUICK_IDENTIFY_OPTIONS: Mapping[str, Any] = MappingProxyType(
    {"cluster_spread_bins": float("inf"), "resonant_lines": False})


def crowd_identify_options(options: Mapping[str, Any] | None = None) -> dict[str, Any]:
    """:data:`CROWD_IDENTIFY_OPTIONS` updated with ``options``."""
    return {**CROWD_IDENTIFY_OPTIONS, **dict(options or {})}


#: Labels of peaks that an identification called a bridge mode.
MODE_LABELS: tuple[str, ...] = ("mode", "bridge")
#: Labels of peaks that may vote when there are not ``K`` modes (unclassified). No other label
#: votes: not identification's ``pacing``, ``pedestrian`` or ``hump``, and not a peak some
#: other tool called ``"harmonic"``.
OPEN_LABELS: tuple[str, ...] = ("unknown", "")

#: The two-sided 95 % quantile of the standard normal distribution.
Z95 = 1.959963984540054

#: How a mode's frequency is estimated from its members (see :func:`consensus`).
ESTIMATORS: tuple[str, ...] = ("one-sided", "trimmed-mean", "median")


class PeakLike(Protocol):
    """What aggregation needs from one peak (``pedsense.signal.Peak`` fits)."""

    frequency_hz: float
    snr: float
    label: str
    uncertainty_hz: float


class IdentificationLike(Protocol):
    """What aggregation needs from one recording's identification."""

    peaks: Sequence[PeakLike]
    resolution_hz: float


@dataclass(frozen=True, eq=False)
class CrowdPeaks:
    """Column arrays of the peaks of many recordings of one bridge.

    ``recording_id``, ``frequency_hz``, ``snr``, ``uncertainty_hz`` and ``label``
    have one entry per peak; ``recordings`` lists every recording in the set
    (also those without any usable peak), so support fractions use the right
    total. ``start_time`` (datetime64, optional) is per peak; ``recording_start_time``
    (datetime64, optional, one entry per entry of ``recordings``, in the same order) is each
    recording's, so that :func:`pedsense.crowd.tracking.track` also counts the recordings
    without any peak in their window (as it does with a store's ``PeaksFrame``).

    ``recording_activity`` (optional, one entry per entry of ``recordings``, in
    the same order): what the pedestrian declared they did, ``"walking"``,
    ``"standing"``, ``"jumping"``, ``"deck"`` (a sensor lying on the deck, no body)
    or ``"unknown"``. A declared activity decides whether the one-sided estimator
    reads a recording as a walker's (nearly unbiased), a deck sensor's (unbiased)
    or a fixed pedestrian's (lowered by their mass); where it is unknown, a gait
    comb (a ``pacing`` peak) decides. A person standing while someone else
    walks past records that walker's comb but still adds their own mass.
    """

    recording_id: np.ndarray
    frequency_hz: np.ndarray
    snr: np.ndarray
    uncertainty_hz: np.ndarray
    label: np.ndarray
    recordings: np.ndarray
    start_time: np.ndarray | None = None
    recording_activity: np.ndarray | None = None
    recording_start_time: np.ndarray | None = None

    def __post_init__(self) -> None:
        rid = np.asarray(self.recording_id, dtype=np.int64)
        f = np.asarray(self.frequency_hz, dtype=np.float64)
        n = rid.shape[0]
        cols = {
            "snr": np.asarray(self.snr, dtype=np.float64),
            "uncertainty_hz": np.asarray(self.uncertainty_hz, dtype=np.float64),
            "label": np.asarray(self.label).astype(np.str_),
        }
        for name, arr in (("frequency_hz", f), *cols.items()):
            if arr.shape != (n,):
                raise InputError(f"CrowdPeaks.{name} has shape {arr.shape}, expected ({n},)")
        recs_in = np.asarray(self.recordings, dtype=np.int64).ravel()
        recs, first = np.unique(recs_in, return_index=True)
        if n and not np.all(np.isin(rid, recs)):
            raise InputError("CrowdPeaks: some peaks belong to recordings not in `recordings`")
        set_ = object.__setattr__
        set_(self, "recording_id", rid)
        set_(self, "frequency_hz", f)
        for name, arr in cols.items():
            set_(self, name, arr)
        set_(self, "recordings", recs)
        if self.start_time is not None:
            st = np.asarray(self.start_time)
            if st.shape != (n,):
                raise InputError("CrowdPeaks.start_time must have one entry per peak")
            set_(self, "start_time", st)
        if self.recording_activity is not None:
            raw = np.asarray(self.recording_activity).astype(np.str_)
            # normalised once per distinct value (a handful), not per recording
            vals, inv = np.unique(raw, return_inverse=True)
            act = np.array([v.strip().lower() for v in vals], dtype=np.str_)[inv.reshape(raw.shape)]
            if act.shape != recs_in.shape:
                raise InputError("CrowdPeaks.recording_activity must have one entry per "
                                 f"recording ({recs_in.size}), got shape {act.shape}")
            set_(self, "recording_activity", act[first])
        if self.recording_start_time is not None:
            rst = np.asarray(self.recording_start_time)
            if rst.shape != recs_in.shape:
                raise InputError("CrowdPeaks.recording_start_time must have one entry per "
                                 f"recording ({recs_in.size}), got shape {rst.shape}")
            set_(self, "recording_start_time", rst[first])

    def __len__(self) -> int:
        return int(self.frequency_hz.shape[0])

    @property
    def n_recordings(self) -> int:
        return int(self.recordings.shape[0])

    def walker_recordings(self) -> np.ndarray:
        """Ids of the recordings the one-sided estimator reads as walkers' (ascending).

        A declared ``walking`` is a walker and a declared ``standing``, ``jumping``
        or ``deck`` is not, whatever the spectrum shows; otherwise a recording with a
        ``pacing`` peak (a gait comb) is a walker's.
        """
        comb = np.unique(self.recording_id[_label_in(self.label, ("pacing",))])
        if self.recording_activity is None:
            return comb
        act = self.recording_activity
        declared_walk = self.recordings[act == "walking"]
        fixed = self.recordings[_label_in(act, ("standing", "jumping", "deck"))]
        return np.union1d(np.setdiff1d(comb, fixed), declared_walk)

    def unloaded_recordings(self) -> np.ndarray:
        """Ids of the recordings declared ``deck``: a sensor without a body (ascending).

        They add no mass, so every estimator reads them unbiased (the one-sided
        likelihood without a shift; ``prefer_walkers`` counts them with the walkers).
        """
        if self.recording_activity is None:
            return np.zeros(0, dtype=np.int64)
        return self.recordings[self.recording_activity == "deck"]

    @classmethod
    def from_frame(cls, frame: Any) -> CrowdPeaks:
        """From a :class:`pedsense.store.PeaksFrame` (or any object with the same columns)."""
        return cls(
            recording_id=frame.recording_id,
            frequency_hz=frame.frequency_hz,
            snr=frame.snr,
            uncertainty_hz=frame.uncertainty_hz,
            label=frame.label,
            recordings=frame.recordings,
            start_time=getattr(frame, "start_time", None),
            recording_activity=getattr(frame, "recording_activity", None),
            recording_start_time=getattr(frame, "recording_start_time", None),
        )

    @classmethod
    def from_identifications(
        cls,
        identifications: Mapping[int, IdentificationLike] | Sequence[IdentificationLike],
        activities: Mapping[int, str | None] | Sequence[str | None] | None = None,
        *,
        start_times: Mapping[int, datetime] | Sequence[datetime] | None = None,
    ) -> CrowdPeaks:
        """From in-memory identifications (``{recording_id: Identification}`` or a list).

        Bridge modes (``Identification.modes``, incl. camel-hump pairs) are
        added as ``mode`` peaks; ``bridge``-labelled peaks are replaced by them.
        ``activities``: each recording's declared activity, keyed (or ordered)
        like ``identifications``; ``None`` entries are ``"unknown"``.
        ``start_times``: when each recording started, time-zone-aware datetimes keyed (or
        ordered) like ``identifications``, one per identification; with them the peaks
        carry ``start_time`` (UTC, microseconds, as the store keeps it) and
        :func:`pedsense.crowd.tracking.track` runs on the result without a store.
        """
        items = (
            list(identifications.items())
            if isinstance(identifications, Mapping)
            else list(enumerate(identifications))
        )
        act: np.ndarray | None = None
        if activities is not None:
            if isinstance(activities, Mapping):
                act_l = [activities.get(k) for k, _ in items]
            else:
                act_l = list(activities)
                if len(act_l) != len(items):
                    raise InputError(f"{len(act_l)} activities for {len(items)} identifications")
            act = np.array([str(a) if a is not None else "unknown" for a in act_l], dtype=np.str_)
        rec_start = None if start_times is None else _start_times(start_times, items)
        rid: list[int] = []
        f: list[float] = []
        snr: list[float] = []
        unc: list[float] = []
        lab: list[str] = []
        n_peaks: list[int] = []
        for key, ident in items:
            rows = peak_records(ident)
            n_peaks.append(len(rows))
            for p in rows:
                rid.append(int(key))
                f.append(p.frequency_hz)
                snr.append(p.snr)
                unc.append(p.uncertainty_hz)
                lab.append(p.label)
        return cls(
            np.asarray(rid, dtype=np.int64),
            np.asarray(f, dtype=float),
            np.asarray(snr, dtype=float),
            np.asarray(unc, dtype=float),
            np.asarray(lab, dtype=np.str_) if lab else np.empty(0, dtype="<U1"),
            np.asarray([int(k) for k, _ in items], dtype=np.int64),
            start_time=None if rec_start is None else np.repeat(rec_start, n_peaks),
            recording_activity=act,
            recording_start_time=rec_start,
        )

    def select(self, mask: np.ndarray) -> CrowdPeaks:
        """The peaks where ``mask`` holds (all recordings are kept)."""
        return CrowdPeaks(
            self.recording_id[mask],
            self.frequency_hz[mask],
            self.snr[mask],
            self.uncertainty_hz[mask],
            self.label[mask],
            self.recordings,
            None if self.start_time is None else self.start_time[mask],
            self.recording_activity,
            self.recording_start_time,
        )

    def restrict(self, recordings: np.ndarray) -> CrowdPeaks:
        """Only the peaks (and recordings) whose recording id is in ``recordings``."""
        recs = np.asarray(recordings, dtype=np.int64).ravel()
        m = np.isin(self.recording_id, recs)
        return CrowdPeaks(
            self.recording_id[m],
            self.frequency_hz[m],
            self.snr[m],
            self.uncertainty_hz[m],
            self.label[m],
            recs,
            None if self.start_time is None else self.start_time[m],
            self._activity_of(recs),
            self._start_of(recs),
        )

    def _activity_of(self, recordings: np.ndarray) -> np.ndarray | None:
        """The declared activity of each of ``recordings`` (``"unknown"`` for ids not here)."""
        if self.recording_activity is None:
            return None
        if self.recordings.size == 0:
            return np.full(recordings.shape, "unknown")
        j = np.clip(np.searchsorted(self.recordings, recordings), 0, self.recordings.size - 1)
        return np.where(self.recordings[j] == recordings, self.recording_activity[j], "unknown")

    def _start_of(self, recordings: np.ndarray) -> np.ndarray | None:
        """The start time of each of ``recordings`` (NaT for ids not here)."""
        if self.recording_start_time is None:
            return None
        rst = self.recording_start_time
        if self.recordings.size == 0:
            return np.full(recordings.shape, np.datetime64("NaT"), dtype=rst.dtype)
        j = np.clip(np.searchsorted(self.recordings, recordings), 0, self.recordings.size - 1)
        return np.where(self.recordings[j] == recordings, rst[j], np.datetime64("NaT"))


def _start_times(
    start_times: Mapping[int, datetime] | Sequence[datetime], items: list[tuple[Any, Any]]
) -> np.ndarray:
    """``start_times`` (keyed or ordered like ``items``) as UTC datetime64[us], one per item;
    a missing, naive or non-datetime entry is a one-line :class:`InputError`."""
    if isinstance(start_times, Mapping):
        missing = [k for k, _ in items if k not in start_times]
        if missing:
            raise InputError(f"start_times has no entry for recording {missing[0]!r}")
        pairs = [(f"start_times[{k!r}]", start_times[k]) for k, _ in items]
    else:
        try:
            if isinstance(start_times, str | bytes | datetime):
                raise TypeError
            times = list(start_times)
        except TypeError:
            raise InputError("start_times must be a list of datetimes (one per identification) "
                             f"or a mapping keyed like them, got {type(start_times).__name__}"
                             ) from None
        if len(times) != len(items):
            raise InputError(f"{len(times)} start_times for {len(items)} identifications")
        pairs = [(f"start_times[{i}]", t) for i, t in enumerate(times)]
    us = [_utc_us(t, what) for what, t in pairs]
    return np.array(us, dtype="datetime64[us]")


def _utc_us(t: Any, what: str) -> np.datetime64:
    if not isinstance(t, datetime):
        raise InputError(f"{what} must be a datetime, got {type(t).__name__}")
    if t.tzinfo is None or t.tzinfo.utcoffset(t) is None:
        raise InputError(f"{what} {t.isoformat()} has no time zone; pass an aware datetime "
                         "(e.g. datetime(..., tzinfo=datetime.UTC))")
    return np.datetime64(t.astimezone(UTC).replace(tzinfo=None), "us")


class PeakRecord(NamedTuple):
    """One row of :func:`peak_records`: a tuple ``(frequency_hz, amplitude, snr,
    uncertainty_hz, label)`` with named fields, so ``PeakRow(**record._asdict())`` stores it
    whatever the two orders."""

    frequency_hz: float
    amplitude: float
    snr: float
    uncertainty_hz: float
    label: str


def peak_records(ident: Any, max_peaks: int | None = None) -> list[PeakRecord]:
    """One recording's peaks as ``(frequency_hz, amplitude, snr, uncertainty_hz, label)`` rows
    (:class:`PeakRecord`).

    Bridge modes come first as ``mode`` rows (their refined frequency: Lorentzian
    centre or camel-hump pair's split-fit centre; amplitude of the strongest peak within one
    resolution of it); ``bridge``-labelled peaks are dropped (the modes stand for
    them); the other peaks follow by decreasing SNR, up to ``max_peaks`` rows
    in all (never fewer than the modes).

    The order is not :class:`pedsense.store.PeakRow`'s (``frequency_hz, amplitude, snr,
    label, uncertainty_hz``): to store a row, pass its fields by name,
    ``PeakRow(**record._asdict())``.
    """
    rows: list[PeakRecord] = []
    modes = tuple(getattr(ident, "modes", None) or ())
    peaks = list(ident.peaks)
    res = float(getattr(ident, "resolution_hz", 0.0) or 0.0)
    for m in modes:
        near = [p.amplitude for p in peaks if abs(p.frequency_hz - m.frequency_hz) <= max(res, 1e-9)]
        amp = float(max(near)) if near else 0.0
        rows.append(PeakRecord(float(m.frequency_hz), amp, float(m.snr), float(m.uncertainty_hz),
                               "mode"))
    others = [p for p in peaks if p.label != "bridge"] if modes else peaks
    others.sort(key=lambda p: -float(p.snr) if np.isfinite(p.snr) else np.inf)
    for p in others:
        rows.append(PeakRecord(float(p.frequency_hz), float(p.amplitude), float(p.snr),
                               float(p.uncertainty_hz), str(p.label)))
    if max_peaks is not None:
        rows = rows[: max(int(max_peaks), len(modes))]
    return rows


@dataclass(frozen=True)
class CrowdMode:
    """One consensus frequency.

    Attributes
    ----------
    frequency_hz
        The refined frequency (see :func:`consensus`: the one-sided maximum-likelihood
        value, the trimmed weighted mean or the weighted median of the members).
    ci_hz
        ~95 % confidence interval: the profile-likelihood interval (one-sided), mean
        +- 1.96 sigma / sqrt(n) (trimmed mean) or the order-statistic interval of the
        median; always contains ``frequency_hz``.
    spread_hz
        Robust spread of the members (1.4826 x median absolute deviation).
    support
        Number of recordings that voted for the mode.
    fraction
        ``support / n_recordings``.
    recording_ids
        The supporting recordings (ascending).
    member_frequencies_hz
        Each supporting recording's peak frequency (same order as ``recording_ids``).
    """

    frequency_hz: float
    ci_hz: tuple[float, float]
    spread_hz: float
    support: int
    fraction: float
    recording_ids: tuple[int, ...] = ()
    member_frequencies_hz: tuple[float, ...] = field(default=(), repr=False)

    def to_dict(self, *, evidence: bool = True) -> dict[str, Any]:
        d: dict[str, Any] = {
            "frequency_hz": float(self.frequency_hz),
            "ci_hz": [float(self.ci_hz[0]), float(self.ci_hz[1])],
            "spread_hz": float(self.spread_hz),
            "support": int(self.support),
            "fraction": float(self.fraction),
        }
        if evidence:
            d["recording_ids"] = [int(i) for i in self.recording_ids]
        return d


@dataclass(frozen=True)
class Consensus:
    """The consensus of a set of recordings: modes in ascending frequency.

    ``modes``: one :class:`CrowdMode` each (frequency, 95 % interval, spread, support);
    ``n_recordings``: how many recordings voted (also those without a usable peak);
    ``tolerance_rel``: the relative half-width the vote started from; ``params``: the
    :func:`consensus` settings used (JSON-ready).
    """

    modes: tuple[CrowdMode, ...]
    n_recordings: int
    tolerance_rel: float
    params: dict[str, Any] = field(default_factory=dict)

    @property
    def frequencies_hz(self) -> tuple[float, ...]:
        """Every mode's ``frequency_hz`` (Hz, ascending)."""
        return tuple(m.frequency_hz for m in self.modes)

    def nearest(self, frequency_hz: float, rel_tol: float | None = None) -> CrowdMode | None:
        """The mode closest (relatively) to ``frequency_hz``, within ``rel_tol`` if given."""
        if not self.modes:
            return None
        f = np.array(self.frequencies_hz)
        k = int(np.argmin(np.abs(np.log(f / frequency_hz))))
        if rel_tol is not None and abs(f[k] / frequency_hz - 1.0) > rel_tol:
            return None
        return self.modes[k]

    def to_dict(self, *, evidence: bool = True) -> dict[str, Any]:
        return {
            "n_recordings": int(self.n_recordings),
            "tolerance_rel": float(self.tolerance_rel),
            "modes": [m.to_dict(evidence=evidence) for m in self.modes],
            "params": dict(self.params),
        }


# --- vectorised helpers ------------------------------------------------------------------


def _group_starts(keys: np.ndarray) -> np.ndarray:
    """Start index of each run of equal values in a sorted array."""
    if keys.size == 0:
        return np.empty(0, dtype=np.int64)
    return np.flatnonzero(np.r_[True, keys[1:] != keys[:-1]])


def _rank_in_group(keys: np.ndarray) -> np.ndarray:
    """0, 1, 2, ... within each run of equal values of a sorted array."""
    starts = _group_starts(keys)
    counts = np.diff(np.r_[starts, keys.size])
    return np.arange(keys.size) - np.repeat(starts, counts)


def _label_in(labels: np.ndarray, values: Sequence[str]) -> np.ndarray:
    """``labels`` equal to any of ``values`` (elementwise string comparisons; faster than isin)."""
    out = np.zeros(labels.shape, dtype=bool)
    for v in values:
        out |= labels == v
    return out


def select_candidates(peaks: CrowdPeaks, top_k: int = 8) -> np.ndarray:
    """Indices of each recording's top-``top_k`` voting candidates (modes first, then by SNR):
    peaks labelled as in :data:`MODE_LABELS` or :data:`OPEN_LABELS`; any other label never
    votes."""
    if top_k < 1:
        raise InputError(f"top_k must be at least 1, got {top_k}")
    lab = peaks.label
    is_mode = _label_in(lab, MODE_LABELS)
    votes = is_mode | _label_in(lab, OPEN_LABELS)
    ok = votes & np.isfinite(peaks.frequency_hz) & (peaks.frequency_hz > 0)
    idx = np.flatnonzero(ok)
    if idx.size == 0:
        return idx
    snr = np.where(np.isfinite(peaks.snr[idx]), peaks.snr[idx], 0.0)
    # one int64 sort key: recording, then modes first, then decreasing SNR
    snr_rank = np.empty(idx.size, dtype=np.int64)
    snr_rank[np.argsort(-snr, kind="stable")] = np.arange(idx.size)
    rid_dense = np.searchsorted(peaks.recordings, peaks.recording_id[idx]).astype(np.int64)
    prio = np.where(is_mode[idx], 0, 1).astype(np.int64)
    key = (rid_dense * 2 + prio) * idx.size + snr_rank
    idx = idx[np.argsort(key)]
    rank = _rank_in_group(peaks.recording_id[idx])
    return idx[rank < top_k]


def _weighted_median_sorted(
    values: np.ndarray, weights: np.ndarray, starts: np.ndarray
) -> np.ndarray:
    """Weighted median of each group; ``values`` sorted within groups given by ``starts``."""
    n = values.size
    counts = np.diff(np.r_[starts, n])
    cw = np.cumsum(weights)
    before = np.r_[0.0, cw][starts]
    total = np.add.reduceat(weights, starts)
    target = before + 0.5 * total
    # first index in each group where the cumulative weight reaches half the group's weight
    pos = np.searchsorted(cw, target - 1e-12 * np.maximum(total, 1e-300), side="left")
    pos = np.clip(pos, starts, starts + counts - 1)
    return values[pos]


def _order_stat_ci(values: np.ndarray, starts: np.ndarray,
                   used: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """~95 % distribution-free CI of each group's median (values sorted within groups).

    With ``used``, only those members count (every group must keep at least one).
    """
    if used is not None and not np.all(used):
        grp = np.repeat(np.arange(starts.size), np.diff(np.r_[starts, values.size]))[used]
        values = values[used]
        starts = np.searchsorted(grp, np.arange(starts.size))
    n = np.diff(np.r_[starts, values.size]).astype(float)
    half = 0.5 * Z95 * np.sqrt(n)
    lo_rank = np.clip(np.floor(0.5 * n - half), 0, n - 1).astype(np.int64)
    hi_rank = np.clip(np.ceil(0.5 * n + half) - 1, 0, n - 1).astype(np.int64)
    return values[starts + lo_rank], values[starts + hi_rank]


def auto_tolerance(peaks: CrowdPeaks, cand: np.ndarray, factor: float = 3.0,
                   bounds: tuple[float, float] = (0.006, 0.03)) -> float:
    """Relative clustering half-width: ``factor`` x the median relative uncertainty, clipped."""
    u = peaks.uncertainty_hz[cand] / peaks.frequency_hz[cand]
    u = u[np.isfinite(u) & (u > 0)]
    if u.size == 0:
        return float(bounds[0] * 2)
    return float(np.clip(factor * np.median(u), *bounds))


#: Coincidence test of the identified modes of a cluster that has enough strong ones
#: (:func:`consensus`, ``coincidence_alpha_modes``).
COINCIDENCE_ALPHA_MODES = 0.7


def consensus(
    peaks: CrowdPeaks | Any,
    *,
    top_k: int = 8,
    tolerance_rel: float | None = None,
    min_fraction: float = 0.2,
    min_support: int = 2,
    band_hz: tuple[float, float] | None = None,
    uncertainty_floor_rel: float = 0.002,
    estimator: str = "one-sided",
    trim_sigmas: float = 2.5,
    max_tolerance_rel: float = 0.03,
    prefer_walkers: bool = True,
    min_walker_support: int = 3,
    walker_preference_below_hz: float = 9.0,
    fixed_shift_scale_rel: float = FIXED_SHIFT_SCALE_REL,
    walker_shift_scale_rel: float = WALKER_SHIFT_SCALE_REL,
    walker_t_dof: float = WALKER_T_DOF,
    outlier_fraction: float = OUTLIER_FRACTION,
    unclassified_uncertainty_rel: float = 0.01,
    min_mode_fraction: float = 0.1,
    split_gap_rel: float = 0.05,
    split_walker_ratio: float = 1.0 / 3.0,
    coincidence_alpha: float | None = 0.3,
    coincidence_alpha_modes: float | None = COINCIDENCE_ALPHA_MODES,
    coincidence_background_rel: float = 0.2,
    strong_mode_snr_db: float = 12.0,
    modal_mass_kg: float | None = None,
) -> Consensus:
    """Vote the consensus modes of a set of recordings of one bridge.

    Parameters
    ----------
    peaks
        A :class:`CrowdPeaks` or a :class:`pedsense.store.PeaksFrame`.
    top_k
        Candidates per recording (modes first, then the strongest unknown peaks).
    tolerance_rel
        Relative half-width of a cluster; ``None``: :func:`auto_tolerance`
        (3 x the median relative peak uncertainty, within 0.6-3 %). It seeds the
        vote; each cluster's window then adapts to 4 robust sigmas of its
        members, up to ``max_tolerance_rel`` and half-way to the next cluster.
    min_fraction, min_support
        A mode needs votes from at least ``max(min_support, min_fraction * n)``
        of the ``n`` recordings.
    min_mode_fraction
        ... of which at least ``min_mode_fraction * n`` must be identified modes
        (label ``mode``/``bridge``), not unclassified peaks: a cluster of weak
        unknown peaks only is noise that lined up. At 40 Hz a 1 % window is 0.8 Hz
        wide, and 20 records' top-8 candidates put a few votes into any such window
        by chance (measured on 200 cached blind 20-crowds: 458 modes more than
        3 % from every FE mode below f_b3 without the rule, 14 with it, at the
        cost of f_b2 within 0.5 % in 91 % of trials instead of 94 %).
    band_hz
        Only candidates in ``[low, high]`` vote.
    uncertainty_floor_rel
        Relative floor added (in quadrature) to each peak's uncertainty for the
        refinement weights, so that no single over-confident peak dominates.
    estimator
        ``"one-sided"`` (default): the maximum-likelihood frequency of a model
        that knows what a pedestrian's added mass does
        (:mod:`pedsense.crowd.onesided`): a walker's recording (see
        :meth:`CrowdPeaks.walker_recordings`: declared ``walking``, else one with a
        ``pacing`` peak, a gait comb) reads the mode
        lowered by the walking body's small expected shift
        (``walker_shift_scale_rel``), with a Student-t error of its stated uncertainty; a
        recording declared ``deck`` (:meth:`CrowdPeaks.unloaded_recordings`: a sensor
        without a body) reads it with the same error and no shift; any other
        recording (a person standing or jumping at one spot) reads it
        lowered by an exponentially distributed shift whose mean follows the
        standing body's dynamic mass (``fixed_shift_scale_rel`` below 6 Hz, half
        that at 9 Hz, a sixth at 15 Hz), so its estimate is a soft lower bound;
        a share ``outlier_fraction`` of those are wrong peaks. The CI is the
        95 % profile-likelihood interval. Unclassified peaks that vote count with
        at least ``unclassified_uncertainty_rel``. Measured on 200 cached blind
        crowd trials per N (seeds 0, 4242): f_b1 within 0.5 % of the empty
        bridge in 96 % (N = 20) and 82.5 % (N = 5) of trials (95.5 and 81.5 %
        without the walkers' expected shift), against 88 % and 71.5 % with the
        trimmed mean and the walker preference (docs/crowdsensing.md). ``"trimmed-mean"``: the weighted mean of the
        members within ``trim_sigmas`` robust sigmas (1.4826 MAD) of the
        weighted median, CI mean +- 1.96 sigma/sqrt(n): the estimator for
        recordings without added mass (a fixed sensor) or already corrected for
        it. ``"median"``: the weighted median, with the order-statistic CI.
    prefer_walkers, min_walker_support, walker_preference_below_hz
        With ``"trimmed-mean"`` or ``"median"``: where at least
        ``min_walker_support`` walkers' recordings (deck sensors' count with them)
        support a mode below ``walker_preference_below_hz``, its frequency, spread
        and CI come from them alone (support still counts everyone). A walker moves through the
        mode shape and the walking body model (paper Eq. 3) is light, so its
        shift is small (median -0.1 % on random bridges), while a person
        standing or jumping at one spot shifts f_b1 by more than 1 % in ~10 % of
        cases; above 9 Hz the standing body (paper Eq. 1) weighs in at less than
        half its mass (Re m_dyn / M = 0.49 at 9 Hz, 0.16 at 15 Hz).
    coincidence_alpha, coincidence_background_rel, strong_mode_snr_db
        A cluster that has fewer than ``min_mode_fraction * n`` identified modes of at least
        ``strong_mode_snr_db`` (what a single record reports) must have its densest
        ``2 tol`` of votes unlikely by chance: with the local density of all candidates
        within +-``coincidence_background_rel`` (natural log frequency) outside its window,
        the scan-statistic chance that some ``2 tol`` window over the candidates' range holds
        its count (:func:`_beats_coincidence`) must stay below ``coincidence_alpha``
        (``None``: off). At
        5-20 x f_b1 each record's candidates are dense and a relative window collects
        several by chance; with crowd records identified at 10 dB
        (:data:`CROWD_IDENTIFY_OPTIONS`) many of them are "modes", so the
        identified-mode rule alone let chance clusters through (measured blind, 400
        N = 20 trials: 789 of 1 786 consensus modes more than 3 % from every FE mode;
        with the test 60 of 956, against 28 of 899 at 12 dB, docs/crowdsensing.md). Every
        cluster tested lost true modes of five-record crowds, whose own ripples make their
        neighbourhood dense; so clusters with enough strong modes are not tested. A
        hump-pair mode carries its weaker hump's SNR, so a walker's pair whose weaker hump
        is below ``strong_mode_snr_db`` counts as weak (also for the coupled-split rule); a
        mode stored without an SNR counts as strong. The 12 dB is a single record's base
        threshold; records longer than ~45 s have a raised one
        (``identify.false_alarm_snr_db``), which this does not follow.
    coincidence_alpha_modes
        A cluster with enough strong modes skips that test, but its *identified modes* must
        beat the chance coincidence of the identified modes around it: the same scan
        statistic over the modes alone (the ripples and unclassified peaks that made true
        modes' neighbourhoods dense are not modes), kept when below this (``None``: off).
        Measured 2026-12-15: real rigid-ground walks (the four Oxford recordings, each crossing
        time-warped to its own cadence, 0.88-1.30x) plus a simulated bridge call 1-4 peaks
        of the gait or the phone "modes" per record, strong ones too, and a strong mode and
        any other record's candidate near it made a consensus mode. Consensus modes more
        than 3 % from every FE mode, before / with this test: 18 / 7 in 40 five-record
        crowds and 43 / 7 in 20 ten-record crowds (seeds 0-4, where 0.7 was chosen);
        29 / 10 and 49 / 13 on seeds 5-9; 0 / 0 and 5 / 5 in 10 twenty-record crowds
        (``scripts/real_gait_crowd.py``; with the pacing rules and gait blank of that day,
        7 / 7 became 5 / 4, 10 / 13 became 2 / 1 and 0 / 5 became 0 / 0). Only one of these crowds found a true mode (an
        f_b3, lost with the test): the gait buries the bridge. On the simulated crowds of
        ``validate --crowd`` (seven seeds, 100 trials each; two new seeds at N = 10) such
        modes went 128 -> 55 (N = 5), 125 -> 18 (N = 10) and 58 -> 36 (N = 20); f_b1 within
        0.5 % moved by 0, +3 and 0 trials, f_b2 by -33, -5 and 0 (at 0.5: -2, +3, +1 and
        -44, -5, 0; at 0.3: -7, +3, +1 and -85, -9, -2).
    split_gap_rel, split_walker_ratio
        A mode at most ``split_gap_rel`` below the next kept one is dropped when at least
        ``min_walker_support`` light sensors (walkers, :meth:`CrowdPeaks.walker_recordings`,
        and deck sensors, :meth:`CrowdPeaks.unloaded_recordings`) identified the upper
        one as a mode of at least ``strong_mode_snr_db`` and at most ``split_walker_ratio``
        as many identified the lower one: it is the pedestrians' coupled split, not a bridge mode. A body standing or
        jumping at one spot near its own resonance (5.7 Hz) turns f_b1 into two coupled
        modes and its record shows both; the light walking body does not, and a real
        bridge mode would be seen by the light sensors as well. Modes are judged from
        the top down, each against the nearest mode above it that stays. Measured on
        400 cached blind crowd trials (N = 20 and 5, seeds 0 and 4242): the rule dropped
        4 modes, 3 of them spurious ones 1.5-3 % below f_b1 of 4.7 Hz and 6.3-6.6 Hz
        bridges (each trial becomes a hit), one that changed nothing, and no mode within
        1 % of an FE mode. ``split_gap_rel=0`` turns it off. It applies whatever the
        estimator, so also to the hinted crowd metric.
    fixed_shift_scale_rel, walker_shift_scale_rel, walker_t_dof, outlier_fraction, unclassified_uncertainty_rel
        The one-sided likelihood's settings (see ``estimator``;
        ``walker_shift_scale_rel``: a walker's expected shift, in units of the walking
        body's Re m_dyn / (1.1 m), :func:`pedsense.crowd.onesided.walker_shift_rel`).
    modal_mass_kg
        The bridge's modal mass (kg, the same for every mode: m_b L / 2 of a uniform
        simply supported span), if known, e.g. from its drawings. The one-sided
        likelihood then derives every pedestrian's shift from it (each person's own
        load unknown, :func:`pedsense.crowd.onesided.known_mass_shifts_rel`) instead of
        the population scales ``fixed_shift_scale_rel`` and ``walker_shift_scale_rel``.
        Measured on 400 cached blind crowd trials (docs/crowdsensing.md, §1 step 3):
        f_b1 within 0.5 % in 99 % of N = 20 trials, against 95.5 % without it.
        The other estimators ignore it.
    """
    if estimator not in ESTIMATORS:
        raise InputError(f"estimator must be one of {', '.join(map(repr, ESTIMATORS))}, "
                         f"got {estimator!r}")
    if not isinstance(peaks, CrowdPeaks):
        peaks = CrowdPeaks.from_frame(peaks)
    if not 0.0 <= min_fraction <= 1.0:
        raise InputError(f"min_fraction must be in [0, 1], got {min_fraction}")
    if min_support < 1:
        raise InputError(f"min_support must be at least 1, got {min_support}")
    if not 0.0 <= min_mode_fraction <= 1.0:
        raise InputError(f"min_mode_fraction must be in [0, 1], got {min_mode_fraction}")
    if coincidence_alpha is not None and not coincidence_alpha > 0:
        raise InputError(f"coincidence_alpha must be positive or None, got {coincidence_alpha}")
    if coincidence_alpha_modes is not None and not coincidence_alpha_modes > 0:
        raise InputError("coincidence_alpha_modes must be positive or None, got "
                         f"{coincidence_alpha_modes}")
    if (not max_tolerance_rel < coincidence_background_rel < 1.0
            or not np.isfinite(strong_mode_snr_db)):
        raise InputError(f"coincidence_background_rel must lie between max_tolerance_rel "
                         f"({max_tolerance_rel}) and 1 and strong_mode_snr_db must be finite, got "
                         f"{coincidence_background_rel} and {strong_mode_snr_db}")
    if not (0.0 <= split_gap_rel < 1.0 and 0.0 <= split_walker_ratio < 1.0):
        raise InputError(f"split_gap_rel and split_walker_ratio must be in [0, 1), got "
                         f"{split_gap_rel} and {split_walker_ratio}")
    if modal_mass_kg is not None and not (np.isfinite(modal_mass_kg) and modal_mass_kg > 0):
        raise InputError(f"modal_mass_kg must be a positive number of kg, got {modal_mass_kg}")
    if not (0.0 <= outlier_fraction < 1.0 and walker_t_dof > 0 and fixed_shift_scale_rel > 0
            and unclassified_uncertainty_rel >= 0 and 0.0 <= walker_shift_scale_rel < 0.1):
        raise InputError("outlier_fraction must be in [0, 1), walker_t_dof and "
                         "fixed_shift_scale_rel positive, unclassified_uncertainty_rel >= 0, "
                         "walker_shift_scale_rel in [0, 0.1)")
    n_rec = peaks.n_recordings
    params = {"estimator": estimator, "top_k": top_k, "min_fraction": min_fraction, "min_support": min_support,
              "band_hz": None if band_hz is None else [float(b) for b in band_hz],
              "prefer_walkers": bool(prefer_walkers), "min_walker_support": int(min_walker_support),
              "walker_preference_below_hz": float(walker_preference_below_hz),
              "fixed_shift_scale_rel": float(fixed_shift_scale_rel),
              "walker_shift_scale_rel": float(walker_shift_scale_rel),
              "walker_t_dof": float(walker_t_dof), "outlier_fraction": float(outlier_fraction),
              "unclassified_uncertainty_rel": float(unclassified_uncertainty_rel),
              "min_mode_fraction": float(min_mode_fraction),
              "split_gap_rel": float(split_gap_rel),
              "split_walker_ratio": float(split_walker_ratio),
              "coincidence_alpha": None if coincidence_alpha is None else float(coincidence_alpha),
              "coincidence_alpha_modes": (None if coincidence_alpha_modes is None
                                          else float(coincidence_alpha_modes)),
              "coincidence_background_rel": float(coincidence_background_rel),
              "strong_mode_snr_db": float(strong_mode_snr_db),
              "modal_mass_kg": None if modal_mass_kg is None else float(modal_mass_kg)}
    cand = select_candidates(peaks, top_k)
    if band_hz is not None:
        f_c = peaks.frequency_hz[cand]
        cand = cand[(f_c >= band_hz[0]) & (f_c <= band_hz[1])]
    tol = float(tolerance_rel) if tolerance_rel is not None else auto_tolerance(peaks, cand)
    if not 0.0 < tol < 0.5:
        raise InputError(f"tolerance_rel must be in (0, 0.5), got {tol}")
    params["tolerance_rel"] = tol
    need = max(int(min_support), int(np.ceil(min_fraction * n_rec - 1e-9)))
    params["required_support"] = need
    if cand.size == 0 or n_rec == 0:
        return Consensus((), n_rec, tol, params)

    x = np.log(peaks.frequency_hz[cand])
    rid = peaks.recording_id[cand]
    u = peaks.uncertainty_hz[cand]
    f = peaks.frequency_hz[cand]
    snr_known = np.isfinite(peaks.snr[cand])
    snr = np.where(snr_known, peaks.snr[cand], 0.0)
    prio = np.where(_label_in(peaks.label[cand], MODE_LABELS), 0, 1)

    # vote density on a log-frequency grid
    o = np.argsort(x, kind="stable")
    x, rid, u, f, snr, prio, snr_known = x[o], rid[o], u[o], f[o], snr[o], prio[o], snr_known[o]
    h = tol / 4.0
    lo = x[0] - 2 * tol
    nb = int(np.ceil((x[-1] + 2 * tol - lo) / h)) + 1
    b = np.minimum(((x - lo) / h).astype(np.int64), nb - 1)
    counts = np.bincount(b, minlength=nb).astype(np.int64)
    w = 4  # bins per tolerance
    c = np.r_[0, np.cumsum(counts)]
    idx = np.arange(nb)
    dens = c[np.minimum(idx + w + 1, nb)] - c[np.maximum(idx - w, 0)]
    left = np.r_[-1, dens[:-1]]
    right = np.r_[dens[1:], -1]
    is_max = (dens >= left) & (dens > right) & (dens >= need)
    cands = np.flatnonzero(is_max)
    # a maximum is the right end of its run of equal densities (few votes make such plateaus):
    # its centre is the middle of the run, not its end, which can lie a tolerance off the votes
    runs = np.r_[0, np.flatnonzero(np.diff(dens) != 0) + 1]
    run_start = runs[np.searchsorted(runs, cands, side="right") - 1]
    # non-maximum suppression: strongest first, centres at least 2 tol apart
    by_strength = np.lexsort((cands, -dens[cands]))
    order = cands[by_strength]
    centres: list[float] = []
    centre_x = lo + (0.5 * (run_start[by_strength] + order) + 0.5) * h
    for cx in centre_x:  # loop over clusters, not peaks
        if all(abs(cx - y) >= 2 * tol for y in centres):
            centres.append(float(cx))
    if not centres:
        return Consensus((), n_rec, tol, params)

    modes: list[CrowdMode] = []
    cen = np.sort(np.array(centres))
    tol_c = np.full(cen.size, tol)
    # assign around the grid centres, then recentre each cluster on its members' median and
    # widen its window to 4 robust sigmas of its members (never below tol, never beyond
    # max_tolerance_rel or half-way to the next centre); three times
    for _ in range(3):
        lab, dist = _assign(x, cen, tol_c)
        m = lab >= 0
        if not np.any(m):
            return Consensus((), n_rec, tol, params)
        grp = lab[m]
        og = np.lexsort((x[m], grp))
        xs, gs = x[m][og], grp[og]
        st = _group_starts(gs)
        cnt_g = np.diff(np.r_[st, xs.size])
        med_g = xs[st + cnt_g // 2]
        dev = np.abs(xs - np.repeat(med_g, cnt_g))
        od = np.lexsort((dev, np.repeat(np.arange(st.size), cnt_g)))
        mad_g = dev[od][st + cnt_g // 2]
        new_c = cen.copy()
        new_t = tol_c.copy()
        new_c[gs[st]] = med_g
        new_t[gs[st]] = np.clip(4.0 * 1.4826 * mad_g, tol, max(tol, max_tolerance_rel))
        weight = np.zeros(cen.size)
        weight[gs[st]] = cnt_g
        o = np.argsort(new_c)
        cen, tol_c, weight = _merge_overlapping(new_c[o], new_t[o], weight[o])
        if cen.size > 1:
            gap = np.diff(cen) / 2
            tol_c = np.minimum(tol_c, np.r_[gap, np.inf])
            tol_c = np.minimum(tol_c, np.r_[np.inf, gap])
            tol_c = np.maximum(tol_c, min(tol, float(gap.min())))

    lab, dist = _assign(x, cen, tol_c)
    m = np.flatnonzero(lab >= 0)
    # one vote per recording per cluster: its identified mode, else its strongest peak
    o = np.lexsort((dist[m], -snr[m], prio[m], rid[m], lab[m]))
    m = m[o]
    first = np.r_[True, (lab[m][1:] != lab[m][:-1]) | (rid[m][1:] != rid[m][:-1])]
    m = m[first]
    # a mode needs its votes *concentrated*: at least `need` of them within one seed
    # tolerance of some point of its window (the adapted window only gathers the rest of its
    # members), so a widened window over uniformly scattered noise peaks does not become a
    # mode; "some point", not its centre: a window widened over a field of weak ripples may
    # recentre off the dense core that seeded it (measured: 15 recordings' modes at
    # 6.63-6.80 Hz lost, the centre having drifted with 20 ripples at 6.4-7.0 Hz)
    core = _densest_count(lab[m], x[m], cen.size, tol)
    m = m[core[lab[m]] >= need]
    g = lab[m]
    st = _group_starts(g)
    if m.size == 0:
        return Consensus((), n_rec, tol, params)
    # members sorted by frequency within each group for median/CI
    o = np.lexsort((f[m], g))
    mm = m[o]
    g = lab[mm]
    st = _group_starts(g)
    fv = f[mm]
    uu = u[mm]
    floor = uncertainty_floor_rel * fv
    uu = np.where(np.isfinite(uu) & (uu > 0), uu, floor)
    wts = 1.0 / (uu**2 + floor**2)
    cnt = np.diff(np.r_[st, fv.size])
    # the members that estimate each mode: its walkers where there are enough of them
    used = np.ones(fv.size, dtype=bool)
    one_sided = estimator == "one-sided"
    unloaded = np.isin(rid[mm], peaks.unloaded_recordings())
    # walkers refine (one-sided, prefer_walkers) and vouch for modes (the coupled-split rule)
    walker = np.isin(rid[mm], peaks.walker_recordings())
    if prefer_walkers and not one_sided:
        # walkers and body-free sensors: the members with little or no added mass
        light = walker | unloaded
        n_walk = np.add.reduceat(light.astype(np.int64), st)
        low = np.add.reduceat(fv, st) / cnt < walker_preference_below_hz
        used = np.where(np.repeat((n_walk >= min_walker_support) & low, cnt), light, True)
    n_used = np.add.reduceat(used.astype(np.int64), st)
    wts = np.where(used, wts, 0.0)
    fmed = _weighted_median_sorted(fv, wts, st)
    # MAD of the used members around the weighted median
    dev = np.abs(fv - np.repeat(fmed, cnt))
    gd = np.repeat(np.arange(st.size), cnt)
    od = np.lexsort((np.where(used, dev, np.inf), gd))
    devs = np.where(used, dev, np.inf)[od]
    mad = 0.5 * (devs[st + (n_used - 1) // 2] + devs[st + n_used // 2])
    sigma = 1.4826 * mad
    if estimator == "median":
        centre = fmed
        ci_lo, ci_hi = _order_stat_ci(fv, st, used)
    elif one_sided:
        # filled per kept cluster below
        centre, ci_lo, ci_hi = fmed.copy(), fmed.copy(), fmed.copy()
    else:
        sig_rep = np.repeat(np.maximum(sigma, np.median(floor)), cnt)
        inl = (dev <= trim_sigmas * sig_rep) & used
        wi = np.where(inl, wts, 0.0)
        sw = np.add.reduceat(wi, st)
        centre = np.where(sw > 0, np.add.reduceat(wi * fv, st) / np.where(sw > 0, sw, 1.0), fmed)
        n_in = np.add.reduceat(inl.astype(np.int64), st)
        # spread of the inliers around their mean (robust sigma if too few)
        half = Z95 * np.maximum(sigma, 1e-12 * fmed) / np.sqrt(np.maximum(n_in, 1))
        ci_lo, ci_hi = centre - half, centre + half
    # a mode needs some recordings that identified it as one (a cluster of unclassified
    # peaks only is noise that happened to line up)
    need_modes = int(np.ceil(min_mode_fraction * n_rec - 1e-9))
    n_mode_votes = np.add.reduceat((prio[mm] == 0).astype(np.int64), st)
    keep = (cnt >= need) & (n_mode_votes >= need_modes)
    # modes a single record would report (its default 12 dB threshold), not only the weaker
    # ones a crowd record is identified with (CROWD_IDENTIFY_OPTIONS)
    # (a mode stored without its SNR counts as strong, as every mode did before)
    strong = (prio[mm] == 0) & (~snr_known[mm] | (snr[mm] >= 10.0 ** (strong_mode_snr_db / 20.0)))
    n_strong = np.add.reduceat(strong.astype(np.int64), st)
    weak_only = keep & (n_strong < need_modes)
    if coincidence_alpha is not None:
        # a cluster that needs weak modes to qualify must also beat the chance coincidence
        # of the candidates around it
        chance = ~_beats_coincidence(x, cen[g[st]], tol_c[g[st]], core[g[st]], tol,
                                     coincidence_alpha, coincidence_background_rel)
        keep &= ~(weak_only & chance)
    by_strong = keep & ~weak_only & (n_strong > 0)
    if coincidence_alpha_modes is not None and np.any(by_strong):
        # one that qualifies by strong modes: its identified modes must beat the chance
        # coincidence of the identified modes around it (real gaits' records call several
        # peaks of their own "modes", strong ones too)
        votes = prio[mm] == 0
        core_m = _densest_count(g[votes], x[mm][votes], cen.size, tol)
        chance_m = ~_beats_coincidence(x[prio == 0], cen[g[st]], tol_c[g[st]], core_m[g[st]],
                                       tol, coincidence_alpha_modes, coincidence_background_rel,
                                       x_range=(float(x[0]) - coincidence_background_rel,
                                                float(x[-1]) + coincidence_background_rel))
        keep &= ~(by_strong & chance_m)
    if one_sided:
        # an unclassified peak inside the cluster is weak evidence: its interpolation error
        # locates a tone, not whether that tone is the mode
        s_rel = np.sqrt(uu**2 + floor**2) / fv
        s_rel = np.where(prio[mm] == 1, np.maximum(s_rel, unclassified_uncertainty_rel), s_rel)
        for k, s0 in enumerate(st):  # loop over clusters, not peaks
            if not keep[k]:
                continue
            sl = slice(s0, s0 + cnt[k])
            centre[k], ci_lo[k], ci_hi[k] = one_sided_ml(
                fv[sl], s_rel[sl], walker[sl], shift_scale_rel=fixed_shift_scale_rel,
                walker_shift_scale_rel=walker_shift_scale_rel,
                t_dof=walker_t_dof, outlier_fraction=outlier_fraction, unloaded=unloaded[sl],
                modal_mass_kg=modal_mass_kg)
    fmed = centre
    ids_all = rid[mm]
    # per cluster, the light sensors (walkers, deck sensors) that identified it as a mode
    # (the coupled-split rule)
    n_light = np.add.reduceat(((walker | unloaded) & strong).astype(np.int64), st)
    light_modes: list[int] = []
    for k, s0 in enumerate(st):
        if not keep[k]:
            continue
        light_modes.append(int(n_light[k]))
        sl = slice(s0, s0 + cnt[k])
        ids = ids_all[sl]
        oi = np.argsort(ids, kind="stable")
        fm = float(fmed[k])
        modes.append(
            CrowdMode(
                frequency_hz=fm,
                ci_hz=(min(float(ci_lo[k]), fm), max(float(ci_hi[k]), fm)),
                spread_hz=float(1.4826 * mad[k]),
                support=int(cnt[k]),
                fraction=float(cnt[k] / n_rec),
                recording_ids=tuple(ids[oi].tolist()),
                member_frequencies_hz=tuple(fv[sl][oi].tolist()),
            )
        )
    order = sorted(range(len(modes)), key=lambda i: modes[i].frequency_hz)
    modes = [modes[i] for i in order]
    light_modes = [light_modes[i] for i in order]
    # from the top down, each mode against the nearest mode above it that stays
    kept: list[int] = []
    for i in range(len(modes) - 1, -1, -1):
        if kept:
            j = kept[-1]
            if (modes[i].frequency_hz >= modes[j].frequency_hz * (1.0 - split_gap_rel)
                    and light_modes[j] >= max(min_walker_support, 1)
                    and light_modes[i] <= split_walker_ratio * light_modes[j]):
                continue
        kept.append(i)
    modes = [modes[i] for i in sorted(kept)]
    return Consensus(tuple(modes), n_rec, tol, params)


def _beats_coincidence(x: np.ndarray, centres: np.ndarray, windows: np.ndarray, core: np.ndarray,
                       tol: float, alpha: float, background: float,
                       x_range: tuple[float, float] | None = None) -> np.ndarray:
    """Whether each cluster's densest votes beat what the candidates' local density gives by chance.

    ``x``: every candidate's log frequency, sorted. Around each cluster centre the
    candidates within +-``background`` (log units) but outside the cluster's own window
    give a density per log unit; a window of ``2 tol`` then holds Poisson(lam = density x
    2 tol) of them by chance. ``core`` is the most votes in any ``2 tol`` window
    (:func:`_densest_count`), the maximum of a *sliding* window, so it is priced as a scan
    statistic: over L = range / (2 tol) window lengths, P(max >= k) ~ 1 - F(k - 1; lam)
    exp(-(k - lam)(L - 1) p(k; lam)) (Naus' approximation; F, p the Poisson cdf and pmf).
    The cluster stays when that is below ``alpha``. A neighbourhood with no candidates
    counts as one: a density estimated from none is not zero.

    Changed 2026-12-15 (a newcomer's 12-walker crowd showed a 27.2 Hz "mode" of noise peaks):
    the test used to price the core as one fixed window, P(Poisson >= k) x L, 0.14 there,
    where a Monte Carlo of the same Poisson field gives P(max >= 6) = 0.44; and an empty
    neighbourhood (lam = 0) let any cluster pass.

    ``x_range``: the log-frequency range the candidates could fall in (default: that of
    ``x``); a sub-field (the identified modes alone) is priced over the whole field's range
    widened by ``background`` each side, not over the few octaves (or, in a crowd of two
    close modes and nothing else, the 4 %) its own members happen to span.
    """
    from scipy.stats import poisson

    x0, x1 = (x[0], x[-1]) if x_range is None else x_range

    lo = np.searchsorted(x, centres - background)
    hi = np.searchsorted(x, centres + background, side="right")
    w_lo = np.searchsorted(x, centres - windows)
    w_hi = np.searchsorted(x, centres + windows, side="right")
    n_bg = np.maximum((hi - lo) - (w_hi - w_lo), 1)
    # the neighbourhood and the window, both clipped to the candidates' range
    outer = np.minimum(centres + background, x1) - np.maximum(centres - background, x0)
    inner = np.minimum(centres + windows, x1) - np.maximum(centres - windows, x0)
    span = outer - np.clip(inner, 0.0, None)
    lam = n_bg / np.maximum(span, 2.0 * tol) * 2.0 * tol
    n_windows = max((x1 - x0) / (2.0 * tol), 1.0)
    k = np.maximum(core, 1).astype(float)
    p = 1.0 - poisson.cdf(k - 1, lam) * np.exp(
        -np.maximum(k - lam, 0.0) * (n_windows - 1.0) * poisson.pmf(k, lam))
    return p < alpha


def _densest_count(labels: np.ndarray, x: np.ndarray, n_clusters: int, tol: float) -> np.ndarray:
    """Per cluster, the most votes within any interval of width ``2 tol`` (log frequency)."""
    out = np.zeros(n_clusters, dtype=np.int64)
    o = np.lexsort((x, labels))
    lab_s, x_s = labels[o], x[o]
    starts = _group_starts(lab_s)
    ends = np.r_[starts[1:], lab_s.size]
    for a, b in zip(starts, ends, strict=True):  # loop over clusters, not peaks
        xs = x_s[a:b]
        out[lab_s[a]] = int(np.max(np.searchsorted(xs, xs + 2.0 * tol, side="right")
                                   - np.arange(xs.size)))
    return out


def _merge_overlapping(
    centres: np.ndarray, tols: np.ndarray, weights: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Merge neighbouring clusters whose centres lie inside each other's window.

    Two groups of votes that overlap that much are one mode seen with scatter (or a
    coupled pair no single crossing can resolve); the merged centre is the
    vote-weighted mean, its window the larger of the two. Loops over clusters only.
    """
    c, t, w = list(centres), list(tols), list(weights)
    i = 0
    while i < len(c) - 1:
        if c[i + 1] - c[i] < max(t[i], t[i + 1]) and (w[i] > 0 or w[i + 1] > 0):
            tot = w[i] + w[i + 1]
            c[i] = (c[i] * w[i] + c[i + 1] * w[i + 1]) / tot
            t[i] = max(t[i], t[i + 1])
            w[i] = tot
            del c[i + 1], t[i + 1], w[i + 1]
            i = max(i - 1, 0)
        else:
            i += 1
    return np.array(c), np.array(t), np.array(w)


def _assign(
    x: np.ndarray, centres: np.ndarray, tol: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Index of the nearest centre within its ``tol`` of each (log) value, -1 if none; distances."""
    j = np.searchsorted(centres, x)
    jl = np.clip(j - 1, 0, centres.size - 1)
    jr = np.clip(j, 0, centres.size - 1)
    dl = np.abs(x - centres[jl])
    dr = np.abs(x - centres[jr])
    best = np.where(dl <= dr, jl, jr)
    dist = np.minimum(dl, dr)
    return np.where(dist <= tol[best], best, -1), dist


def consensus_from_identifications(
    identifications: Mapping[int, IdentificationLike] | Iterable[IdentificationLike],
    activities: Mapping[int, str | None] | Sequence[str | None] | None = None,
    **kwargs: Any,
) -> Consensus:
    """Shortcut: :func:`consensus` of in-memory identifications (``activities``:
    each recording's declared activity, see :class:`CrowdPeaks`)."""
    if not isinstance(identifications, Mapping):
        identifications = list(identifications)
    return consensus(CrowdPeaks.from_identifications(identifications, activities), **kwargs)
