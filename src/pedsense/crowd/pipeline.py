"""Per-recording work (read -> identify -> peaks) and the ingest of many files into the store.

The per-recording step, :func:`process_recording`, is a pure top-level function of a
small picklable :class:`RecordingTask`; it returns a plain :class:`ProcessedRecording`.
So it runs the same in-process, in a ``concurrent.futures.ProcessPoolExecutor``
(``workers=N``) or on a Dask ``distributed`` cluster (``scheduler=ADDRESS``): for
Dask the task carries the file's bytes, so workers need no shared file system.
Storing happens in the calling process, in chunks, through
:meth:`pedsense.store.Store.ingest_many` (each chunk one transaction).

:func:`expand_paths` turns command-line paths into tasks: files, folders
(recursively; a folder that is itself a phyphox/Sensor Logger export is one
recording) and zips (a zip export is one recording, also one zipped with its top-level
folder; any other zip is walked like a folder: each app export folder in it is one task,
each other recording file one more, ``__MACOSX/``, ``._*`` and ``.DS_Store`` none). A file found by walking a folder or a
zip that fails to read and is plainly no acceleration recording
(:func:`pedsense.recordings.probe.not_a_recording`: notes, a step counter's log) is
*skipped*, not failed; a file named on the command line is always read.
A file that decodes to the samples of a recording already stored for the bridge
(:func:`signal_fingerprint`: a CSV and that CSV zipped) is stored once.
"""

from __future__ import annotations

import math
import os
import tempfile
import zipfile
from collections.abc import Callable, Collection, Iterable, Sequence
from dataclasses import dataclass, field, replace
from datetime import UTC, datetime
from pathlib import Path, PurePosixPath
from typing import Any

import numpy as np

from pedsense.crowd.start_times import (
    FILE_TIME_SOURCES,
    INGEST_TIME_SOURCE,
    MTIME_SOURCE,
    RECORDING_SOURCE,
    earliest_member_time,
    earliest_time,
    zip_member_time,
)
from pedsense.errors import InputError, PedsenseError
from pedsense.recordings.bundle import is_junk, special_file_kind
from pedsense.recordings.bundle import member_name as _member_name

#: File suffixes considered recordings when walking folders and zips (a file among them that
#: is plainly no recording is skipped: see :func:`process_recording`).
RECORDING_SUFFIXES = (".csv", ".txt", ".tsv", ".json", ".zip", ".xlsx")
#: Peaks kept per recording in the store (modes first, then by SNR).
STORED_PEAKS = 16
#: Metadata keys of a recording copied into the store (JSON scalars only).
_META_KEYS = ("format", "device", "vertical_method", "column", "speed_mps", "position_m",
              "raw_sample_rate_hz", "start_time_utc")


@dataclass(frozen=True)
class RecordingTask:
    """One recording to process.

    ``name`` is what people see (path, or ``archive.zip/member.csv``). ``path``
    is read when ``data`` is None; otherwise ``data`` (and ``sidecar``, a
    pedsense-CSV's JSON) are written to a temporary folder under ``name``'s
    file name and read from there. ``mtime`` (UTC seconds) stands in for the
    start time when the file carries no clock; ``mtime_source`` says what time it is
    (:data:`pedsense.crowd.start_times.FILE_TIME_SOURCES`: the file's modification time, or a
    zip member's own time, see :func:`expand_paths`). With neither a clock nor ``mtime`` the
    start time is when the recording is processed
    (:data:`~pedsense.crowd.start_times.INGEST_TIME_SOURCE`). ``error`` marks a task that
    failed before reading (an archive member with an unsafe or repeated name).
    ``walked``: the file was found by walking a folder or a zip (not named by the
    user), so if it fails to read and is plainly no recording it is skipped.
    """

    name: str
    path: str | None = None
    data: bytes | None = None
    sidecar: bytes | None = None
    mtime: float | None = None
    activity: str | None = None
    pedestrian_mass_kg: float | None = None
    span_m: float | None = None
    identify_options: tuple[tuple[str, Any], ...] = ()
    error: str | None = None
    walked: bool = False
    mtime_source: str = MTIME_SOURCE

    def with_bytes(self) -> RecordingTask:
        """A copy that carries the file's bytes (for workers without the file system)."""
        if self.data is not None or self.path is None:
            return self
        p = Path(self.path)
        side = p.with_suffix(".json")
        if p.is_dir():  # an export folder travels as a deterministic zip of itself
            return replace(self, data=_member_bytes(str(p)))
        return replace(
            self, data=p.read_bytes(),
            sidecar=side.read_bytes() if p.suffix.lower() == ".csv" and side.is_file() else None,
        )


@dataclass(frozen=True)
class ProcessedRecording:
    """What :func:`process_recording` found (plain, picklable values).

    ``error`` is a one-line message when the file could not be read or
    identified (then the other fields are empty). ``skipped`` says why a file found
    by walking a folder or zip is no recording (:func:`pedsense.recordings.probe.not_a_recording`;
    neither stored nor a failure). ``peaks`` rows are
    ``(frequency_hz, amplitude, snr, uncertainty_hz, label)``.
    """

    name: str
    path: str | None
    error: str | None = None
    start_time: str | None = None
    duration_s: float = 0.0
    sample_rate_hz: float = 0.0
    format: str = "unknown"
    device: str | None = None
    activity: str = "unknown"
    pedestrian_mass_kg: float | None = None
    metadata: dict[str, Any] = field(default_factory=dict)
    peaks: tuple[tuple[float, float, float, float, str], ...] = ()
    skipped: str | None = None
    #: :func:`signal_fingerprint` of the samples read
    signal_sha256: str | None = None

    @property
    def ok(self) -> bool:
        """Read and identified (neither failed nor skipped)."""
        return self.error is None and self.skipped is None


#: Grid (s for times, m/s^2 for accelerations) on which :func:`signal_fingerprint` compares
#: samples: far below any phone's resolution (~1e-3 m/s^2), far above the last bits in which
#: two machines' floating point may differ (~1e-15).
FINGERPRINT_GRID = 1e-7
#: Where on the grid the cells' edges lie (a fraction of a cell, irrational-looking): a
#: value written with few decimals (0.0123) lies mid-cell, never on an edge, where the last
#: bits would decide its cell.
_FINGERPRINT_PHASE = 0.3183098861837907


def signal_fingerprint(rec: Any) -> str:
    """Hex SHA-256 of a recording's samples: its sample rate (to 1e-6 Hz: readers derive it
    from the times in different ways, 100 Hz or 100.0000000000021 Hz), its times from the
    first and its vertical accelerations, each as its cell of :data:`FINGERPRINT_GRID`.

    Two files that decode to the same samples (a CSV, and that CSV zipped; an export folder
    and its zip) are one recording, whatever their bytes, names, metadata or start-time
    stand-ins: the store keeps one (:attr:`pedsense.store.RecordingInfo.signal_sha256`).
    """
    import hashlib

    def cells(x: np.ndarray) -> bytes:
        c = np.floor(x / FINGERPRINT_GRID + _FINGERPRINT_PHASE)
        return np.clip(c, -(2.0**62), 2.0**62).astype("<i8").tobytes()  # no int64 overflow

    h = hashlib.sha256(b"pedsense-signal-v1\0")
    h.update(np.float64(round(rec.sample_rate_hz, 6)).tobytes())
    h.update(cells(rec.time_s - rec.time_s[0]))
    h.update(cells(rec.acceleration_mps2))
    return h.hexdigest()


def _json_scalar(v: Any) -> bool:
    return v is None or isinstance(v, str | bool | int | float)


class _FileFailure(Exception):
    """One file's failure, with its one-line message already written."""


def _failure_message(exc: BaseException, name: str, renames: Sequence[tuple[str, str]] = ()) -> str:
    """One line naming the file. An exception that is no input error is a bug, and says so.
    A reader's advice to pass ``column=``, which ingest has not (one recording per file, read
    as it is), is said as what it can honour: the file's header (:func:`_ingest_words`)."""
    text = (_ingest_words(exc) if isinstance(exc, PedsenseError) else str(exc)).strip()
    msg = text.splitlines()[0] if text else type(exc).__name__
    for old, new in renames:
        msg = msg.replace(old, new)
    if not isinstance(exc, PedsenseError | OSError | ValueError):
        msg = f"internal error while reading ({type(exc).__name__}: {msg[:200]}); please report it"
    return msg if name in msg else f"{name}: {msg}"


def _ingest_words(text: Any) -> str:
    """A reader's message or note (or a :class:`PedsenseError`) as ingest says it: the
    ``column=`` it names (:class:`pedsense.errors.Message`), which :func:`ingest_paths` has no
    way to pass, is said as the header names the reader takes without it
    (:data:`pedsense.recordings.generic_csv.BY_HEADER`); other text unchanged."""
    from pedsense.errors import worded
    from pedsense.recordings.generic_csv import BY_HEADER

    if isinstance(text, PedsenseError):
        return text.worded(BY_HEADER)
    return worded(text, BY_HEADER)


def _read_file(path: Path, name: str) -> Any:
    from pedsense.recordings.io import read_recordings

    recs = read_recordings(path)
    if len(recs) > 1:
        cols = ", ".join(str(r.metadata.get("column")) for r in recs)
        raise InputError(
            f"{name}: {len(recs)} pedestrian columns ({cols}); ingest stores one recording per "
            "file: split it into one CSV per pedestrian"
        )
    return recs[0]


def _read(task: RecordingTask) -> Any:
    if task.data is None:
        if task.path is None:
            raise InputError(f"{task.name}: nothing to read")
        return _read_file(Path(task.path), task.name)
    fname = Path(task.name).name or "recording"  # the base name only: nothing lands outside tmp
    if task.data[:4] == b"PK\x03\x04" and Path(fname).suffix.lower() not in (".zip", ".xlsx"):
        fname += ".zip"  # an export folder sent as a zip
    with tempfile.TemporaryDirectory(prefix="pedsense-") as tmp:
        p = Path(tmp) / fname
        p.write_bytes(task.data)
        if task.sidecar is not None:
            p.with_suffix(".json").write_bytes(task.sidecar)
        try:
            return _read_file(p, task.name)
        except Exception as exc:
            # messages name the temporary copy: name the original instead
            renames = [(str(p.with_suffix(".json")), str(Path(task.name).with_suffix(".json"))),
                       (str(p), task.name), (tmp + os.sep, "")]
            raise _FileFailure(_failure_message(exc, task.name, renames)) from exc


def _not_a_recording(task: RecordingTask) -> str | None:
    """Why a walked task's file is plainly no recording (``None``: it may be one)."""
    from pedsense.recordings.probe import not_a_recording

    if task.data is not None:
        return not_a_recording(task.data, task.name)
    return None if task.path is None else not_a_recording(task.path, task.name)


def process_recording(task: RecordingTask) -> ProcessedRecording:
    """Read one recording, identify it, and return its peaks and what is known about it.

    Never raises for a bad file: the result's ``error`` holds the one-line reason.
    Any exception while reading or identifying is that file's failure; one that
    is not an input error (a bug) is reported as an internal error, with its type.
    A file found by walking a folder or zip (``task.walked``) that fails to *read* and is
    plainly no recording (:func:`pedsense.recordings.probe.not_a_recording`) is
    ``skipped`` instead; the probe runs only on such failures, so costs good files nothing.
    Hints: ``task.activity``/``task.pedestrian_mass_kg`` override the file's
    metadata; ``task.span_m`` (the bridge's span) is passed to identification.
    ``metadata["start_time_source"]`` says where the start time came from: ``"recording"``
    (the file's own clock), else ``task.mtime_source`` (the time that stood in: the file's
    modification time, or a zip member's own time; :mod:`pedsense.crowd.start_times`).
    """
    from pedsense.crowd.aggregate import crowd_identify_options, peak_records
    from pedsense.recordings.recording import ACTIVITIES
    from pedsense.signal import identify

    if task.error is not None:
        return ProcessedRecording(task.name, task.path, error=task.error)
    try:
        rec = _read(task)
    except Exception as exc:  # noqa: BLE001 - one file's failure must not stop the others
        why = _not_a_recording(task) if task.walked else None
        if why is not None:
            return ProcessedRecording(task.name, task.path, skipped=why)
        msg = str(exc) if isinstance(exc, _FileFailure) else _failure_message(exc, task.name)
        return ProcessedRecording(task.name, task.path, error=msg)
    try:
        meta = dict(rec.metadata)
        activity = task.activity or meta.get("activity")
        if activity is not None:
            activity = str(activity).strip().lower()
        mass = task.pedestrian_mass_kg
        if mass is None:
            mass = meta.get("pedestrian_mass_kg", meta.get("mass_kg"))
        opts = crowd_identify_options(dict(task.identify_options))
        ident = identify(
            rec,
            activity=activity if activity in ACTIVITIES else None,
            pedestrian_mass_kg=None if mass is None else float(mass),
            span_m=task.span_m,
            **opts,
        )
    except Exception as exc:  # noqa: BLE001 - one file's failure must not stop the others
        return ProcessedRecording(task.name, task.path, error=_failure_message(exc, task.name))
    stored_meta = {k: meta[k] for k in _META_KEYS if k in meta and _json_scalar(meta[k])}
    start = meta.get("start_time_utc")
    start_dt: datetime | None = None
    if isinstance(start, str):
        try:
            start_dt = datetime.fromisoformat(start)
            if start_dt.tzinfo is None:
                start_dt = start_dt.replace(tzinfo=UTC)
            stored_meta["start_time_source"] = RECORDING_SOURCE
        except ValueError:
            start_dt = None
    if start_dt is None and task.mtime is not None:
        start_dt = datetime.fromtimestamp(task.mtime, tz=UTC)
        stored_meta["start_time_source"] = task.mtime_source
    elif start_dt is None:  # bytes with no clock and no file time: not 1970, but now
        start_dt = datetime.now(UTC)
        stored_meta["start_time_source"] = INGEST_TIME_SOURCE
    stored_meta["pacing_hz"] = ident.pacing_hz
    stored_meta["min_bridge_snr_db"] = float(opts["min_bridge_snr_db"])
    stored_meta["resolution_hz"] = ident.resolution_hz
    stored_meta["identified_frequencies_hz"] = [float(f) for f in ident.bridge_frequencies_hz]
    # what the reader said about the file (e.g. a cut-off last line it dropped), in ingest's
    # words (_ingest_words: no column= to choose others with)
    reader_notes = [_ingest_words(n) for n in meta.get("notes", ()) if isinstance(n, str)]
    if reader_notes:
        stored_meta["reader_notes"] = reader_notes
    fmt = str(meta.get("format") or "unknown")[:40]
    device = meta.get("device")
    return ProcessedRecording(
        name=task.name,
        path=task.path,
        start_time=start_dt.astimezone(UTC).isoformat(),
        duration_s=float(rec.duration_s),
        sample_rate_hz=float(rec.sample_rate_hz),
        format=fmt,
        device=None if device in (None, "") else str(device)[:200],
        activity=activity or "unknown",
        pedestrian_mass_kg=None if mass is None else float(mass),
        metadata=stored_meta,
        peaks=tuple(peak_records(ident, STORED_PEAKS)),
        signal_sha256=signal_fingerprint(rec),
    )


# --- expanding command-line paths ----------------------------------------------------------


def _is_export(path: Path) -> bool:
    from pedsense.recordings.io import detect_format

    try:
        detect_format(path)
    except PedsenseError:
        return False
    return True


def _zip_members(zf: zipfile.ZipFile) -> tuple[dict[str, zipfile.ZipInfo], list[str]]:
    """Files of an archive by normalised name, and the names that cannot be used safely."""
    members: dict[str, zipfile.ZipInfo] = {}
    unsafe = []
    for info in zf.infolist():
        if info.is_dir():
            continue
        norm = _member_name(info.filename)
        if norm is None or norm in members:
            unsafe.append(info.filename)
        else:
            members[norm] = info
    return members, unsafe


def _export_zip_time(data: bytes | Path) -> tuple[float, str] | None:
    """The earliest own time of the files in a zip export (file or bytes), if it is a zip."""
    import io

    try:
        with zipfile.ZipFile(io.BytesIO(data) if isinstance(data, bytes) else data) as zf:
            return earliest_member_time(zf)
    except (zipfile.BadZipFile, OSError, ValueError, EOFError):
        return None  # not a readable zip: the reader will say so


def _zip_exports(path: Path) -> list[str] | None:
    """The app exports in a zip that is walked (their folders' full member names, ``"b/exp/"``:
    each is one recording), or ``None`` when the zip is one recording: an app export, also
    one zipped with its top-level folder, or one table zipped (:func:`_is_export`). A zip the
    readers cannot open is one recording too: reading it says what is wrong."""
    from pedsense.recordings.bundle import Bundle
    from pedsense.recordings.io import app_export_format, export_folders

    try:
        bundle = Bundle(path)
        if app_export_format(bundle) is not None:
            return None
        exports = export_folders(bundle)
    except PedsenseError:
        return None
    if exports:
        return [bundle.root + f for f, _ in exports]
    return None if _is_export(path) else []


def _export_of(name: str, exports: Collection[str]) -> str | None:
    """The export folder (one of ``exports``) that member ``name`` lies in, if any."""
    parts = name.split("/")[:-1]
    for k in range(1, len(parts) + 1):
        folder = "/".join(parts[:k]) + "/"
        if folder in exports:
            return folder
    return None


def _folder_zip(zf: zipfile.ZipFile, files: dict[str, zipfile.ZipInfo]) -> bytes:
    """An export folder in a zip (its files by name inside the folder) as a zip of its own,
    made as :func:`_member_bytes` zips an export folder on disk (same order, no times), so
    the same export gives the same bytes either way."""
    import io

    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w") as out:
        for rel in sorted(files, key=PurePosixPath):
            out.writestr(zipfile.ZipInfo(rel, date_time=(1980, 1, 1, 0, 0, 0)),
                         zf.read(files[rel]))
    return buf.getvalue()


def _export_files(members: dict[str, zipfile.ZipInfo],
                  exports: Iterable[str]) -> dict[str, dict[str, zipfile.ZipInfo]]:
    """The (non-junk) files of each export folder in a zip, by name inside the folder."""
    folders = set(exports)
    out: dict[str, dict[str, zipfile.ZipInfo]] = {f: {} for f in folders}
    for n, info in members.items():
        f = _export_of(n, folders)
        if f is not None and not is_junk(n):
            out[f][n[len(f):]] = info
    return out


def _zip_tasks(path: Path, hints: dict[str, Any], exports: Sequence[str] = ()) -> list[RecordingTask]:
    """A task per app export folder in a zip that is no export (``exports``, from
    :func:`_zip_exports`: the folder zipped on its own, named ``archive.zip/folder``) and per
    recording file outside them; junk (``__MACOSX/``, ``._*``, ``.DS_Store``) is no task.
    A member's start-time stand-in is its own time
    (:func:`pedsense.crowd.start_times.zip_member_time`; an export folder, or a member that is
    itself a zip export: the earliest of its files'), else the archive's modification time."""
    tasks = []
    mtime = path.stat().st_mtime
    with zipfile.ZipFile(path) as zf:
        members, unsafe = _zip_members(zf)
        folders = _export_files(members, exports)
        for folder, files in folders.items():
            t, source = earliest_time(files.values()) or (mtime, MTIME_SOURCE)
            tasks.append(RecordingTask(f"{path}/{folder.rstrip('/')}", None,
                                       _folder_zip(zf, files), None, t, **hints, walked=True,
                                       mtime_source=source))
        for n in sorted(members):
            if not n.lower().endswith(RECORDING_SUFFIXES) or n.lower().endswith(".json"):
                continue
            if is_junk(n) or _export_of(n, folders.keys()) is not None:
                continue
            side = str(PurePosixPath(n).with_suffix(".json"))
            data = zf.read(members[n])
            csv = n.lower().endswith(".csv")
            sidecar = zf.read(members[side]) if csv and side in members else None
            own = _export_zip_time(data) if n.lower().endswith(".zip") else None
            t, source = own or zip_member_time(members[n]) or (mtime, MTIME_SOURCE)
            tasks.append(RecordingTask(f"{path}/{n}", None, data, sidecar, t, **hints,
                                       walked=True, mtime_source=source))
        tasks.sort(key=lambda t: t.name)
        for n in unsafe:
            norm = _member_name(n)
            if n.lower().endswith(RECORDING_SUFFIXES) and not (norm and is_junk(norm)):
                why = "repeats another member's name" if norm else "leaves the archive"
                tasks.append(RecordingTask(f"{path}/{n}", mtime=mtime, **hints,
                                           error=f"{path}: member {n!r} {why}; not read"))
    return tasks


def expand_paths(
    paths: Iterable[str | os.PathLike[str]],
    *,
    activity: str | None = None,
    pedestrian_mass_kg: float | None = None,
    span_m: float | None = None,
    identify_options: dict[str, Any] | None = None,
) -> list[RecordingTask]:
    """Tasks for files, folders (recursive) and zips; raises before any work for a bad path.

    Files found inside a folder or a zip are marked ``walked`` (see :class:`RecordingTask`).
    Each task's ``mtime``, the start time of a recording with no clock of its own, is the
    file's modification time, except for what lies in a zip: a member of a zip takes its own
    time from the archive (exact UTC from an extended-timestamp or NTFS extra field, else its
    DOS time, local time with no time zone, taken as UTC: ``mtime_source`` says which), and a
    zip export the earliest of its files'; only a member without a time falls back to the
    archive's modification time.

    Raises
    ------
    InputError
        A path that does not exist or is no regular file or folder (a FIFO, a device), or
        paths holding no recording at all.
    """
    from pedsense.crowd.aggregate import crowd_identify_options

    hints = {"activity": activity, "pedestrian_mass_kg": pedestrian_mass_kg, "span_m": span_m,
             "identify_options": tuple(sorted(crowd_identify_options(identify_options).items()))}
    tasks: list[RecordingTask] = []
    plist = [Path(p) for p in paths]
    for p in plist:
        if not p.exists():
            raise InputError(f"{p}: no such file or folder")
        special = special_file_kind(p)
        if special is not None:  # opening a FIFO with no writer would block for ever
            raise InputError(f"{p}: is {special}, not a regular file or a folder; a recording "
                             "is read from a file, a zip or an export folder")
    seen: set[tuple[int, int]] = set()  # folders walked (a folder named twice: once)
    for p in plist:
        if p.is_dir():
            _folder_tasks(p, hints, tasks, seen)
        else:
            tasks.extend(_file_tasks(p, hints))
    if not tasks:
        raise InputError("no recordings found in " + ", ".join(str(p) for p in plist))
    return tasks


def _is_folder_export(p: Path) -> bool:
    """A folder that is one app export (phyphox, Sensor Logger): no subfolders but ``meta``."""
    return _is_export(p) and not any(c.is_dir() and c.name != "meta" for c in p.iterdir())


def _folder_tasks(p: Path, hints: dict[str, Any], tasks: list[RecordingTask],
                  seen: set[tuple[int, int]] | None = None) -> None:
    """Tasks for a folder: an app export is one recording (its ``meta/*.csv`` are not files
    to read alone), also where it lies unzipped inside another folder; else every recording
    file under it is one task. A folder reached again (a symbolic link back up the tree,
    or to a folder walked already) is not walked again."""
    seen = set() if seen is None else seen
    st = p.stat()
    if (st.st_dev, st.st_ino) in seen:
        return
    seen.add((st.st_dev, st.st_ino))
    if _is_folder_export(p):
        tasks.append(RecordingTask(str(p), str(p), mtime=st.st_mtime, **hints))
        return
    for c in sorted(p.iterdir()):
        if c.is_dir():
            _folder_tasks(c, hints, tasks, seen)
        elif c.is_file() and c.suffix.lower() in RECORDING_SUFFIXES:
            if c.suffix.lower() == ".json" and c.with_suffix(".csv").is_file():
                continue  # a pedsense-CSV sidecar
            tasks.extend(_file_tasks(c, hints, walked=True))


def _file_tasks(f: Path, hints: dict[str, Any], walked: bool = False) -> list[RecordingTask]:
    """One task for a file; for a zip that is no export a task per app export folder in it
    and per member outside those (:func:`_zip_tasks`). A zip export (phyphox, Sensor Logger,
    also zipped with its top-level folder; one CSV zipped) takes the earliest of its files'
    own times as start-time stand-in, not the archive's modification time (when it was
    zipped)."""
    zipped = f.suffix.lower() != ".xlsx" and zipfile.is_zipfile(f)
    exports = _zip_exports(f) if zipped else None
    if exports is not None:
        return _zip_tasks(f, hints, exports)  # its members are found by walking it
    t, source = (_export_zip_time(f) if zipped else None) or (f.stat().st_mtime, MTIME_SOURCE)
    return [RecordingTask(str(f), str(f), mtime=t, **hints, walked=walked, mtime_source=source)]


# --- running tasks -------------------------------------------------------------------------


def run_tasks(
    tasks: Sequence[RecordingTask],
    *,
    workers: int | None = None,
    scheduler: str | Any | None = None,
    progress: Callable[[ProcessedRecording], None] | None = None,
) -> list[ProcessedRecording]:
    """Run :func:`process_recording` on every task; results in task order.

    ``workers``: local processes (None or 1: in this process). ``scheduler``: a
    Dask scheduler address (``tcp://host:8786``) or a ``distributed.Client``;
    the tasks then carry their bytes. ``progress`` is called in this process
    after each finished recording.
    """
    if workers is not None and workers < 1:
        raise InputError(f"workers must be at least 1, got {workers}")
    if scheduler is not None and workers is not None:
        raise InputError("give either workers or a scheduler, not both")
    if not tasks:  # e.g. every file stored already: no scheduler to connect to, no processes
        return []
    if scheduler is not None:
        return _run_dask(tasks, scheduler, progress)
    out: list[ProcessedRecording] = []
    if workers is None or workers == 1 or len(tasks) < 2:
        for t in tasks:
            r = process_recording(t)
            out.append(r)
            if progress:
                progress(r)
        return out
    from concurrent.futures import ProcessPoolExecutor

    chunk = max(1, min(16, len(tasks) // (4 * workers)))
    with ProcessPoolExecutor(max_workers=workers) as ex:
        for r in ex.map(process_recording, tasks, chunksize=chunk):
            out.append(r)
            if progress:
                progress(r)
    return out


#: How long (s) connecting to a Dask scheduler may take, handshake included: something that
#: accepts the connection but is no scheduler (a web server) made ``Client`` wait for ever.
SCHEDULER_CONNECT_S = 20.0
#: How long (s) to wait for a reached scheduler's first worker.
SCHEDULER_WORKERS_S = 30.0


def _connect(client_class: Any, scheduler: str) -> Any:
    """A ``distributed.Client`` of ``scheduler``, or :class:`InputError` in one line within
    :data:`SCHEDULER_CONNECT_S`: for a closed port, an unknown host, a malformed address, and
    also for something that accepts the connection but answers as no scheduler (it hung, or
    failed deep inside the protocol: a junk reply asked to allocate 3 EiB). The attempt runs in
    a daemon thread, so a connection that never answers does not keep the process alive."""
    import threading

    box: dict[str, Any] = {}

    def attempt() -> None:
        try:
            box["client"] = client_class(scheduler, timeout="10s")
        except BaseException as exc:  # noqa: BLE001 - whatever it was, the user gets one line
            box["error"] = exc

    thread = threading.Thread(target=attempt, name="pedsense-dask-connect", daemon=True)
    thread.start()
    thread.join(SCHEDULER_CONNECT_S)
    if "client" in box:
        return box["client"]
    if "error" in box:
        exc = box["error"]
        why = " ".join(str(exc).split())[:200] or type(exc).__name__
        raise InputError(f"cannot reach the Dask scheduler {scheduler}: {why}")
    raise InputError(f"cannot reach the Dask scheduler {scheduler}: no scheduler answered "
                     f"within {SCHEDULER_CONNECT_S:g} s (is it a Dask scheduler's address?)")


def _wait_for_workers(client: Any, scheduler: str) -> None:
    """:class:`InputError` if the scheduler has no worker within :data:`SCHEDULER_WORKERS_S`
    (the tasks would wait for ever)."""
    try:
        client.wait_for_workers(1, timeout=SCHEDULER_WORKERS_S)
    except TimeoutError:
        raise InputError(f"the Dask scheduler {scheduler} has no workers (waited "
                         f"{SCHEDULER_WORKERS_S:g} s); start some: dask worker {scheduler}") from None


def _run_dask(
    tasks: Sequence[RecordingTask],
    scheduler: str | Any,
    progress: Callable[[ProcessedRecording], None] | None,
) -> list[ProcessedRecording]:
    try:
        from distributed import Client, as_completed
    except ImportError:
        raise InputError(
            "running on a Dask scheduler (scheduler=...) needs Dask distributed: "
            "pip install 'pedsense[dask]'"
        ) from None
    own = not hasattr(scheduler, "submit")
    client = _connect(Client, scheduler) if own else scheduler
    try:
        if own:
            _wait_for_workers(client, scheduler)
        payload = [t.with_bytes() for t in tasks]
        futures = client.map(process_recording, payload, pure=False)
        index = {f.key: i for i, f in enumerate(futures)}
        results: list[ProcessedRecording | None] = [None] * len(futures)
        for fut in as_completed(futures):
            r = fut.result()
            results[index[fut.key]] = r
            fut.release()
            if progress:
                progress(r)
        return [r for r in results if r is not None]
    finally:
        if own:
            client.close()


# --- into the store ------------------------------------------------------------------------


@dataclass(frozen=True)
class IngestOutcome:
    """One file's fate: stored, already stored, failed (with the reason) or skipped as no
    recording (a file found by walking a folder or zip; ``skipped`` says why)."""

    name: str
    recording_id: int | None
    created: bool
    error: str | None = None
    #: the reader's notes on the file (stored in the recording's metadata as ``reader_notes``)
    notes: tuple[str, ...] = ()
    skipped: str | None = None
    #: the stored start time (ISO 8601, UTC) and where it came from (``metadata["start_time_source"]``)
    start_time: str | None = None
    start_time_source: str | None = None
    #: not stored: the same samples are stored from another file (``recording_id``)
    same_samples: bool = False

    @property
    def start_time_from_mtime(self) -> bool:
        """The recording has no clock of its own: its start time is a file's time (its
        modification time, or a zip member's own time: :data:`FILE_TIME_SOURCES`)."""
        return self.start_time_source in FILE_TIME_SOURCES

    @property
    def message(self) -> str:
        if self.error is not None:
            return f"failed: {self.error}"
        if self.skipped is not None:
            return f"{self.name}: not a recording, skipped: {self.skipped}"
        if self.created:
            return f"{self.name}: stored as recording {self.recording_id}"
        if self.same_samples:
            return (f"{self.name}: the same samples as recording {self.recording_id}, already "
                    "ingested from another file; nothing to do")
        return f"{self.name}: already ingested (recording {self.recording_id}); nothing to do"


def ingest_processed(
    store: Any,
    bridge: str,
    processed: Sequence[ProcessedRecording],
    *,
    chunk_size: int = 200,
    progress: Callable[[int], None] | None = None,
) -> list[IngestOutcome]:
    """Store processed recordings (not failed or skipped ones) in chunks; outcomes in input order.

    Each chunk is one :meth:`Store.ingest_many` transaction; a file already stored
    for the bridge, or the same samples from another file (:func:`signal_fingerprint`), is a
    no-op reported as such.
    """
    from pedsense.store import IngestItem, PeakRow, RecordingInfo

    outcomes: list[IngestOutcome | None] = [None] * len(processed)
    good: list[tuple[int, Any]] = []
    for i, pr in enumerate(processed):
        if pr.skipped is not None:
            outcomes[i] = IngestOutcome(pr.name, None, False, skipped=pr.skipped)
            continue
        if not pr.ok:
            outcomes[i] = IngestOutcome(pr.name, None, False, pr.error)
            continue
        info = RecordingInfo(
            start_time=datetime.fromisoformat(pr.start_time),  # set for every processed one
            duration_s=pr.duration_s,
            sample_rate_hz=pr.sample_rate_hz,
            format=pr.format,
            device=pr.device,
            activity=pr.activity,
            pedestrian_mass_kg=pr.pedestrian_mass_kg,
            source_name=Path(pr.name).name[:500],
            metadata=pr.metadata,
            signal_sha256=pr.signal_sha256,
        )
        peaks = [PeakRow(f, a if math.isfinite(a) else 0.0, s if math.isfinite(s) else None,
                         lab[:32], u if math.isfinite(u) and u >= 0 else None)
                 for f, a, s, u, lab in pr.peaks if math.isfinite(f) and f > 0]
        good.append((i, IngestItem(_raw_source(pr.path, pr.name), info, peaks)))
    for k in range(0, len(good), chunk_size):
        part = good[k : k + chunk_size]
        res = store.ingest_many(bridge, [it for _, it in part])
        for (i, _), r in zip(part, res, strict=True):
            pr = processed[i]
            outcomes[i] = IngestOutcome(pr.name, r.recording_id, r.created,
                                        notes=tuple(pr.metadata.get("reader_notes", ())),
                                        start_time=pr.start_time,
                                        start_time_source=pr.metadata.get("start_time_source"),
                                        same_samples=r.same_samples)
        if progress:
            progress(len(part))
    return [o for o in outcomes if o is not None]


def _raw_source(path: str | None, name: str) -> str | bytes:
    """What the store keeps as a recording's raw file: the file itself; an export folder
    zipped deterministically; an archive member's bytes (see :func:`_member_bytes`)."""
    if path is not None and Path(path).is_file():
        return path
    if path is not None and Path(path).is_dir():
        return _member_bytes(path)
    return _member_bytes(name)


def raw_sha256(task: RecordingTask) -> str | None:
    """Hex SHA-256 of what the store would keep as ``task``'s raw file (its bytes as
    :func:`ingest_processed` stores them), or None where there is none to hash (a task that
    failed before reading, a file that cannot be read: processing reports those)."""
    from pedsense.store.raw import sha256_of

    if task.error is not None:
        return None
    try:
        if task.data is not None:
            return sha256_of(task.data)
        return sha256_of(_raw_source(task.path, task.name))
    except (OSError, InputError, zipfile.BadZipFile):
        return None


def stored_recordings_of_files(
    store: Any, bridge: str, paths: Iterable[str | os.PathLike[str]]
) -> list[tuple[str, int | None]]:
    """``(name, recording id or None)`` per recording :func:`expand_paths` finds under
    ``paths``, in its order: the bridge's recording stored from that file (the same bytes,
    :func:`raw_sha256`), None where there is none. Nothing is read beyond hashing: for
    undoing an ingest (``pedsense bridge remove-recordings --files``). A file that was not
    stored because a recording with the same samples came from another file (a CSV and its
    zip) is None here: its own bytes were never stored."""
    tasks = expand_paths(paths)
    return [(t.name, rid) for t, rid in zip(tasks, _stored_ids(store, bridge, tasks),
                                            strict=True)]


def _stored_ids(store: Any, bridge: str, tasks: Sequence[RecordingTask]) -> list[int | None]:
    """Per task, the bridge's recording stored from the same bytes (:func:`raw_sha256`), or
    None; one store query for all."""
    shas = [raw_sha256(t) for t in tasks]
    stored = store.stored_file_ids(bridge, [s for s in shas if s is not None])
    return [None if s is None else stored.get(s) for s in shas]


def _member_bytes(name: str) -> bytes:
    """The bytes of ``archive.zip/member`` (or a folder export, zipped deterministically)."""
    p = Path(name)
    if p.is_dir():
        import io

        buf = io.BytesIO()
        with zipfile.ZipFile(buf, "w") as zf:
            for f in sorted(p.rglob("*")):
                if f.is_file():
                    info = zipfile.ZipInfo(str(f.relative_to(p)), date_time=(1980, 1, 1, 0, 0, 0))
                    zf.writestr(info, f.read_bytes())
        return buf.getvalue()
    parts = p.parts
    for j in range(len(parts) - 1, 0, -1):
        arch = Path(*parts[:j])
        if arch.is_file() and zipfile.is_zipfile(arch):
            with zipfile.ZipFile(arch) as zf:
                members, _ = _zip_members(zf)
                rest = "/".join(parts[j:])
                info = members.get(rest)
                if info is not None:
                    return zf.read(info)
                files = _export_files(members, [rest + "/"])[rest + "/"]
                if files:  # an export folder in the zip (see _zip_tasks)
                    return _folder_zip(zf, files)
    raise InputError(f"{name}: cannot find its bytes")


class UnreadableFilesError(InputError):
    """:func:`ingest_paths` without ``skip_bad`` found files it cannot read or identify, and
    stored nothing.

    ``errors``: each such file's one-line message, in input order (at least one);
    :attr:`summary` says the first and how many more, and the message adds that
    ``skip_bad=True`` stores the rest (a caller with its own name for that, such as
    ``pedsense ingest --skip-bad``, says :attr:`summary` with it).
    """

    def __init__(self, errors: Sequence[str]) -> None:
        self.errors = tuple(errors)
        super().__init__(f"{self.summary} (skip_bad=True stores the rest)")

    @property
    def summary(self) -> str:
        """``"<first file's error> (and N more); nothing stored"``."""
        more = f" (and {len(self.errors) - 1} more)" if len(self.errors) > 1 else ""
        return f"{self.errors[0]}{more}; nothing stored"


@dataclass(frozen=True)
class IngestReport:
    """Outcome of :func:`ingest_paths`."""

    outcomes: tuple[IngestOutcome, ...]

    @property
    def stored(self) -> int:
        return sum(1 for o in self.outcomes if o.created)

    @property
    def duplicates(self) -> int:
        return sum(1 for o in self.outcomes
                   if o.error is None and o.skipped is None and not o.created)

    @property
    def failed(self) -> tuple[IngestOutcome, ...]:
        return tuple(o for o in self.outcomes if o.error is not None)

    @property
    def skipped(self) -> tuple[IngestOutcome, ...]:
        """Files found by walking a folder or zip that are plainly no recording."""
        return tuple(o for o in self.outcomes if o.skipped is not None)

    @property
    def stored_with_mtime_start(self) -> tuple[IngestOutcome, ...]:
        """Newly stored recordings whose start time is a file modification time."""
        return tuple(o for o in self.outcomes if o.created and o.start_time_from_mtime)


def ingest_paths(
    store: Any,
    bridge: str,
    paths: Iterable[str | os.PathLike[str]],
    *,
    activity: str | None = None,
    pedestrian_mass_kg: float | None = None,
    workers: int | None = None,
    scheduler: str | Any | None = None,
    skip_bad: bool = False,
    identify_options: dict[str, Any] | None = None,
    progress: Callable[[str, int], None] | None = None,
) -> IngestReport:
    """Read, identify and store every recording under ``paths`` for ``bridge``.

    Without ``skip_bad``, a file that cannot be read or identified stops the
    ingest before anything is stored (:class:`UnreadableFilesError`, an :class:`InputError`
    naming the file(s)). A file
    found by walking a folder or zip that is plainly no recording is skipped instead
    (:attr:`IngestReport.skipped`); when every file is, that is an :class:`InputError`.
    A file already stored for the bridge (the same bytes: :func:`raw_sha256`,
    :meth:`pedsense.store.Store.stored_file_ids`) is not read or identified again; its
    outcome is "already ingested". ``progress(stage, n)`` is called with
    ``("total", n_files)`` first (the files to read: not those stored already), then
    ``("process", 1)`` per processed file and ``("store", n)`` per stored chunk.
    ``identify_options``: extra keyword arguments of :func:`pedsense.signal.identify`, over
    :data:`pedsense.crowd.aggregate.CROWD_IDENTIFY_OPTIONS`.
    """
    b = store.get_bridge(bridge)
    paths_list = list(paths)
    all_tasks = expand_paths(paths_list, activity=activity,
                             pedestrian_mass_kg=pedestrian_mass_kg, span_m=b.span_m,
                             identify_options=identify_options)
    # A file stored already (the same bytes) is not read or identified again.
    known = {i: rid for i, rid in enumerate(_stored_ids(store, b.name, all_tasks))
             if rid is not None}
    tasks = [t for i, t in enumerate(all_tasks) if i not in known]
    if progress:
        progress("total", len(tasks))
    processed = run_tasks(
        tasks, workers=workers, scheduler=scheduler,
        progress=(lambda _r: progress("process", 1)) if progress else None,
    )
    skipped = [p for p in processed if p.skipped is not None]
    if skipped and len(skipped) == len(processed) and not known:
        first = skipped[0]
        what = (f"{first.name} is not a recording" if len(skipped) == 1 else
                f"the {len(skipped)} files found are not recordings, e.g. {first.name}")
        raise InputError("no recordings found in " + ", ".join(str(p) for p in paths_list)
                         + f": {what}: {first.skipped}")
    bad = [p for p in processed if p.error is not None]
    if bad and not skip_bad:
        raise UnreadableFilesError(tuple(p.error for p in bad if p.error is not None))
    outcomes = iter(ingest_processed(
        store, b.name, processed,
        progress=(lambda n: progress("store", n)) if progress else None,
    ))
    return IngestReport(tuple(
        IngestOutcome(t.name, known[i], False) if i in known else next(outcomes)
        for i, t in enumerate(all_tasks)
    ))
