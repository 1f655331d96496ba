"""Plain value types that go in and out of the store.

They are frozen dataclasses with no dependency on the signal or recordings
layers: callers convert their own objects into :class:`RecordingInfo` and
:class:`PeakRow` before ingesting. Every constructor validates its fields and
raises :class:`pedsense.errors.InputError` with a one-line message.
"""

from __future__ import annotations

import math
import os
import re
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

import numpy as np

from pedsense.errors import InputError
from pedsense.model.bridge import uniform_modal_mass_kg
from pedsense.model.limits import PEDESTRIAN_MASS_RANGE_KG, check_range

#: Longest accepted peak label, recording format and activity (database column widths).
LABEL_MAX = 32
FORMAT_MAX = 40
ACTIVITY_MAX = 40
DEVICE_MAX = 200
NAME_MAX = 200
SOURCE_NAME_MAX = 500
_HEX64 = re.compile(r"^[0-9a-f]{64}$")


def as_utc(value: datetime, what: str) -> datetime:
    """Return ``value`` converted to UTC; refuse naive datetimes (ambiguous clock)."""
    if not isinstance(value, datetime):
        raise InputError(f"{what} must be a datetime, got {type(value).__name__}")
    if value.tzinfo is None or value.tzinfo.utcoffset(value) is None:
        raise InputError(
            f"{what} {value.isoformat()} has no time zone; pass an aware datetime "
            "(e.g. datetime(..., tzinfo=datetime.UTC))"
        )
    return value.astimezone(UTC)


def _finite(value: Any, what: str) -> float:
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise InputError(f"{what} must be a number, got {value!r}") from None
    if not math.isfinite(x):
        raise InputError(f"{what} must be finite, got {value!r}")
    return x


def _optional_finite(value: Any, what: str) -> float | None:
    """None and NaN both mean 'unknown'."""
    if value is None:
        return None
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise InputError(f"{what} must be a number or None, got {value!r}") from None
    if math.isnan(x):
        return None
    if math.isinf(x):
        raise InputError(f"{what} must be finite, got {value!r}")
    return x


def _text(value: Any, what: str, max_len: int, *, allow_empty: bool = False) -> str:
    if not isinstance(value, str):
        raise InputError(f"{what} must be a string, got {type(value).__name__}")
    s = value.strip()
    if not s and not allow_empty:
        raise InputError(f"{what} must not be empty")
    if len(s) > max_len:
        raise InputError(f"{what} is {len(s)} characters long; at most {max_len} allowed")
    return s


@dataclass(frozen=True)
class Bridge:
    """A monitored footbridge as stored.

    Attributes
    ----------
    id
        Database key.
    name
        Unique name, as given to :meth:`Store.add_bridge`.
    span_m
        Main span in metres.
    notes
        Free text.
    created_at
        When the bridge was added (UTC).
    mass_per_length_kgm
        Deck mass per length in kg/m, if known (e.g. from the drawings); ``None`` otherwise.
    """

    id: int
    name: str
    span_m: float
    notes: str
    created_at: datetime
    mass_per_length_kgm: float | None = None

    @property
    def modal_mass_kg(self) -> float | None:
        """m L / 2, the modal mass of every mode of a uniform simply supported span (None
        when the mass per length is not known)."""
        if self.mass_per_length_kgm is None:
            return None
        return uniform_modal_mass_kg(self.mass_per_length_kgm, self.span_m)


@dataclass(frozen=True)
class RecordingInfo:
    """What is known about one recording (one crossing), besides its raw bytes and peaks.

    Attributes
    ----------
    start_time
        When the recording started; timezone-aware (stored in UTC). If a file
        carries no absolute clock, the caller decides on a stand-in (e.g. the
        file's modification time) and may say so in ``metadata``.
    duration_s
        Length of the record in seconds (> 0).
    sample_rate_hz
        Sample rate of the analysed signal in Hz (> 0).
    format
        Reader that produced it, as ``Recording.metadata["format"]`` names it:
        ``"phyphox"``, ``"sensor-logger"``, ``"csv"``, ``"pedsense-csv"``, ``"simulation"``,
        ... (free text, at most 40 characters).
    device
        Phone or sensor model, if known.
    activity
        ``"walking"``, ``"standing"``, ``"jumping"``, ``"deck"`` (a sensor on the
        bridge, no body) or ``"unknown"`` (free text, at most 40 characters; the
        consensus reads those four, anything else counts as unknown).
    pedestrian_mass_kg
        Body mass if the pedestrian gave it (> 0), else None.
    source_name
        Original file name (for people; the store keys the file by its hash).
    metadata
        Anything else, JSON-serialisable (dict of str to JSON values).
    signal_sha256
        Hex SHA-256 of the decoded samples (lowercase, 64 digits), or None. A recording of
        the bridge with the same samples is the same recording, from another file: the
        ingest is then a no-op (see :class:`IngestResult`). The caller defines the hash
        (:func:`pedsense.crowd.pipeline.signal_fingerprint` for ``pedsense ingest``).
    """

    start_time: datetime
    duration_s: float
    sample_rate_hz: float
    format: str = "unknown"
    device: str | None = None
    activity: str = "unknown"
    pedestrian_mass_kg: float | None = None
    source_name: str | None = None
    metadata: Mapping[str, Any] = field(default_factory=dict)
    signal_sha256: str | None = None

    def __post_init__(self) -> None:
        set_ = object.__setattr__
        set_(self, "start_time", as_utc(self.start_time, "RecordingInfo.start_time"))
        if self.signal_sha256 is not None and not (
            isinstance(self.signal_sha256, str) and _HEX64.match(self.signal_sha256)
        ):
            raise InputError(
                "RecordingInfo.signal_sha256 must be a lowercase hex SHA-256 (64 digits) or "
                f"None, got {self.signal_sha256!r}"
            )
        d = _finite(self.duration_s, "RecordingInfo.duration_s")
        if d <= 0:
            raise InputError(f"RecordingInfo.duration_s must be > 0, got {self.duration_s!r}")
        set_(self, "duration_s", d)
        fs = _finite(self.sample_rate_hz, "RecordingInfo.sample_rate_hz")
        if fs <= 0:
            raise InputError(
                f"RecordingInfo.sample_rate_hz must be > 0, got {self.sample_rate_hz!r}"
            )
        set_(self, "sample_rate_hz", fs)
        set_(self, "format", _text(self.format, "RecordingInfo.format", FORMAT_MAX))
        set_(self, "activity", _text(self.activity, "RecordingInfo.activity", ACTIVITY_MAX))
        if self.device is not None:
            set_(self, "device", _text(self.device, "RecordingInfo.device", DEVICE_MAX))
        if self.source_name is not None:
            set_(
                self,
                "source_name",
                _text(self.source_name, "RecordingInfo.source_name", SOURCE_NAME_MAX),
            )
        m = _optional_finite(self.pedestrian_mass_kg, "RecordingInfo.pedestrian_mass_kg")
        if m is not None:
            check_range("RecordingInfo.pedestrian_mass_kg", m, PEDESTRIAN_MASS_RANGE_KG, "kg")
        set_(self, "pedestrian_mass_kg", m)
        if not isinstance(self.metadata, Mapping):
            raise InputError("RecordingInfo.metadata must be a mapping (dict)")
        meta = dict(self.metadata)
        if any(not isinstance(k, str) for k in meta):
            raise InputError("RecordingInfo.metadata keys must be strings")
        set_(self, "metadata", meta)


@dataclass(frozen=True)
class PeakRow:
    """One spectral peak picked in one recording.

    Attributes
    ----------
    frequency_hz
        Peak frequency (interpolated), Hz, > 0.
    amplitude
        Spectral amplitude at the peak (any finite value; units are the caller's).
    snr
        Signal-to-noise ratio as a linear amplitude ratio over the noise floor (12 dB is
        3.98; :attr:`pedsense.signal.Peak.snr`), or None if not computed. The consensus
        compares modes' SNR with a single record's 12 dB threshold.
    label
        Classification: ``"mode"`` (a recording's bridge mode) or one of identification's
        peak labels (``"bridge"``, ``"pacing"``, ``"hump"``, ``"pedestrian"``, ``"unknown"``);
        ``""`` if none (at most 32 characters). The consensus lets ``"mode"``, ``"bridge"``,
        ``"unknown"`` and ``""`` vote, no other label
        (:func:`pedsense.crowd.aggregate.select_candidates`).
    uncertainty_hz
        Standard uncertainty of ``frequency_hz`` (>= 0), or None.
    """

    frequency_hz: float
    amplitude: float
    snr: float | None = None
    label: str = ""
    uncertainty_hz: float | None = None

    def __post_init__(self) -> None:
        set_ = object.__setattr__
        f = _finite(self.frequency_hz, "PeakRow.frequency_hz")
        if f <= 0:
            raise InputError(f"PeakRow.frequency_hz must be > 0, got {self.frequency_hz!r}")
        set_(self, "frequency_hz", f)
        set_(self, "amplitude", _finite(self.amplitude, "PeakRow.amplitude"))
        set_(self, "snr", _optional_finite(self.snr, "PeakRow.snr"))
        set_(self, "label", _text(self.label, "PeakRow.label", LABEL_MAX, allow_empty=True))
        u = _optional_finite(self.uncertainty_hz, "PeakRow.uncertainty_hz")
        if u is not None and u < 0:
            raise InputError(f"PeakRow.uncertainty_hz must be >= 0 or None, got {u!r}")
        set_(self, "uncertainty_hz", u)


#: What :meth:`Store.ingest` accepts as the raw file: its path or its bytes.
RawSource = bytes | bytearray | memoryview | str | os.PathLike[str]


@dataclass(frozen=True)
class IngestItem:
    """One recording to ingest with :meth:`Store.ingest_many`."""

    raw: RawSource
    info: RecordingInfo
    peaks: Sequence[PeakRow] = ()


@dataclass(frozen=True)
class IngestResult:
    """Outcome of ingesting one recording.

    Attributes
    ----------
    recording_id
        Database key of the recording (the existing one for a duplicate).
    created
        True if this call stored it; False if that file, or a recording with the same
        samples (:attr:`same_samples`), was already stored for the bridge (nothing was
        changed).
    sha256
        Hex SHA-256 of the raw file.
    same_samples
        Not stored because a recording of the bridge from *another* file has the same
        samples (:attr:`RecordingInfo.signal_sha256`); ``recording_id`` is that one.
    """

    recording_id: int
    created: bool
    sha256: str
    same_samples: bool = False

    @property
    def message(self) -> str:
        """One line for people: what happened."""
        if self.created:
            return f"stored as recording {self.recording_id} (sha256 {self.sha256[:12]})"
        if self.same_samples:
            return (
                f"the same samples as recording {self.recording_id}, stored from another "
                "file: nothing to do"
            )
        return (
            f"already stored as recording {self.recording_id} "
            f"(sha256 {self.sha256[:12]}): nothing to do"
        )


@dataclass(frozen=True)
class StoredRecording:
    """A recording row as stored (see :class:`RecordingInfo` for the shared fields).

    ``raw_path`` is the absolute path of the raw file in the content-addressed
    folder; ``raw_relpath`` is what the database holds (relative to the raw folder).
    """

    id: int
    bridge: str
    sha256: str
    source_name: str | None
    format: str
    device: str | None
    start_time: datetime
    duration_s: float
    sample_rate_hz: float
    activity: str
    pedestrian_mass_kg: float | None
    ingested_at: datetime
    raw_relpath: str
    raw_path: Path
    size_bytes: int
    metadata: dict[str, Any]
    #: hash of the decoded samples (:attr:`RecordingInfo.signal_sha256`); None if not given
    signal_sha256: str | None = None


@dataclass(frozen=True)
class BridgeChange:
    """What :meth:`pedsense.store.Store.change_bridge` did: the bridge just before and just
    after the change, both read in its transaction."""

    before: Bridge
    after: Bridge

    def __iter__(self) -> Iterator[Bridge]:  # ``before, after = store.change_bridge(...)``
        return iter((self.before, self.after))


@dataclass(frozen=True)
class RemovalResult:
    """What :meth:`pedsense.store.Store.remove_recordings` removed.

    Attributes
    ----------
    recordings
        The removed recordings as they were stored, by id.
    consensus_windows
        Saved consensus windows of the bridge (``bridge status --save``) removed with them:
        those whose time span held a removed recording's start time, since they were
        computed with it.
    """

    recordings: tuple[StoredRecording, ...]
    consensus_windows: int


@dataclass(frozen=True)
class TimeWindow:
    """A half-open time interval ``[start, end)`` in UTC."""

    start: datetime
    end: datetime

    def __post_init__(self) -> None:
        s = as_utc(self.start, "window start")
        e = as_utc(self.end, "window end")
        if e <= s:
            raise InputError(f"window end {e.isoformat()} must be after start {s.isoformat()}")
        object.__setattr__(self, "start", s)
        object.__setattr__(self, "end", e)


@dataclass(frozen=True)
class ConsensusMode:
    """One consensus frequency of one bridge over one time window.

    Attributes
    ----------
    frequency_hz
        Consensus frequency.
    ci_low_hz, ci_high_hz
        Confidence interval, ``ci_low_hz <= frequency_hz <= ci_high_hz``.
    spread_hz
        Robust spread of the supporting recordings' peaks (>= 0).
    support
        Number of recordings that support the mode (>= 0).
    recording_ids
        Which recordings support it (database keys).
    """

    frequency_hz: float
    ci_low_hz: float
    ci_high_hz: float
    spread_hz: float
    support: int
    recording_ids: tuple[int, ...] = ()

    def __post_init__(self) -> None:
        set_ = object.__setattr__
        f = _finite(self.frequency_hz, "ConsensusMode.frequency_hz")
        lo = _finite(self.ci_low_hz, "ConsensusMode.ci_low_hz")
        hi = _finite(self.ci_high_hz, "ConsensusMode.ci_high_hz")
        if f <= 0:
            raise InputError(f"ConsensusMode.frequency_hz must be > 0, got {f!r}")
        if not lo <= f <= hi:
            raise InputError(
                f"ConsensusMode needs ci_low_hz <= frequency_hz <= ci_high_hz, got {lo} / {f} / {hi}"
            )
        s = _finite(self.spread_hz, "ConsensusMode.spread_hz")
        if s < 0:
            raise InputError(f"ConsensusMode.spread_hz must be >= 0, got {s!r}")
        if isinstance(self.support, bool) or int(self.support) != self.support or self.support < 0:
            raise InputError(f"ConsensusMode.support must be an int >= 0, got {self.support!r}")
        ids = tuple(int(i) for i in np.asarray(self.recording_ids, dtype=np.int64).ravel())
        for name, v in (
            ("frequency_hz", f),
            ("ci_low_hz", lo),
            ("ci_high_hz", hi),
            ("spread_hz", s),
        ):
            set_(self, name, v)
        set_(self, "support", int(self.support))
        set_(self, "recording_ids", ids)


@dataclass(frozen=True)
class ConsensusResult:
    """The consensus of one bridge over one window, as stored by :meth:`Store.save_consensus`.

    ``modes`` are in ascending frequency. ``n_recordings`` is how many
    recordings the window held when it was computed.
    """

    id: int
    bridge: str
    scheme: str
    window: TimeWindow
    computed_at: datetime
    n_recordings: int
    modes: tuple[ConsensusMode, ...]
    params: dict[str, Any]


@dataclass(frozen=True, eq=False)
class PeaksFrame:
    """Column arrays of every stored peak of one bridge (the aggregation read path).

    Per-peak arrays (all the same length, ordered by recording id, then rank):

    ``recording_id`` (int64), ``rank`` (int32: position of the peak in its
    recording's list as ingested), ``start_time`` (datetime64[us], UTC, the
    recording's start), ``frequency_hz``, ``amplitude``, ``snr``,
    ``uncertainty_hz`` (float64; NaN where unknown), ``label`` (str).

    Per-recording arrays: ``recordings`` (int64 ids, ascending),
    ``recording_start_time`` (datetime64[us]) and ``recording_activity`` (str:
    the declared activity, ``"unknown"`` if none was given) cover every recording of the
    bridge in the requested time range *including those without any peak
    (after the label filter)*, so support can be counted against the right total.

    The object also behaves as a read-only mapping of the per-peak arrays
    (``frame["frequency_hz"]``, ``dict(frame)``).
    """

    recording_id: np.ndarray
    rank: np.ndarray
    start_time: np.ndarray
    frequency_hz: np.ndarray
    amplitude: np.ndarray
    snr: np.ndarray
    uncertainty_hz: np.ndarray
    label: np.ndarray
    recordings: np.ndarray
    recording_start_time: np.ndarray
    recording_activity: np.ndarray | None = None

    COLUMNS = (
        "recording_id",
        "rank",
        "start_time",
        "frequency_hz",
        "amplitude",
        "snr",
        "uncertainty_hz",
        "label",
    )

    def __len__(self) -> int:
        return int(self.frequency_hz.shape[0])

    @property
    def n_recordings(self) -> int:
        """Number of recordings in the range (with or without peaks)."""
        return int(self.recordings.shape[0])

    def __getitem__(self, key: str) -> np.ndarray:
        if key not in self.COLUMNS:
            raise KeyError(key)
        return getattr(self, key)

    def keys(self) -> tuple[str, ...]:
        """Names of the per-peak columns."""
        return self.COLUMNS

    def __iter__(self) -> Iterator[str]:
        return iter(self.COLUMNS)

    def as_dict(self) -> dict[str, np.ndarray]:
        """The per-peak columns as a plain dict of arrays."""
        return {k: getattr(self, k) for k in self.COLUMNS}
