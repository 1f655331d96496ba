"""Reading any supported recording into a :class:`Recording`: auto-detection and forcing.

``read_recording`` is the one entry point the CLI and higher layers use. It
accepts a file, a zip archive or an export folder and dispatches on content
(not only the file name):

========================  ==========================================================
format                    recognised by
========================  ==========================================================
``pedsense-csv``          header ``time_s,pedestrian_1_acceleration_mps2,...``
``phyphox``               zip/folder with ``meta/``, or a ``"Time (s)"`` header with
                          x/y/z acceleration columns; xlsx workbooks (by content)
``sensor-logger``         folder/zip with ``Accelerometer.csv`` or
                          ``TotalAcceleration.csv``; ``time,seconds_elapsed,...``
                          headers; ``.json`` exports
``csv``                   anything else that is a numeric table
``xlsx``                  phyphox xlsx (needs openpyxl)
========================  ==========================================================

Every problem with the input raises :class:`~pedsense.errors.RecordingError`
with one line naming the file and the problem.
"""

from __future__ import annotations

import csv
import json
import os
import zipfile
import zlib
from dataclasses import replace
from pathlib import Path, PurePosixPath

from pedsense.errors import Message, Parameter, RecordingError
from pedsense.recordings.bundle import Bundle, special_file_kind
from pedsense.recordings.pedsense_csv import (
    is_simulation_sidecar,
    looks_like_pedsense_csv,
    read_pedsense_csv,
)
from pedsense.recordings.plausibility import check_analysable
from pedsense.recordings.recording import Recording
from pedsense.recordings.tabular import (
    HEAD_BYTES,
    TableShapeError,
    decode_head,
    is_xlsx_zip,
    sniff,
    starts_like_json,
)

#: Values accepted by ``format=`` (``"auto"`` detects).
FORMATS: tuple[str, ...] = ("auto", "pedsense-csv", "phyphox", "sensor-logger", "csv", "xlsx")


def _head(path: Path) -> bytes:
    with open(path, "rb") as fh:
        return fh.read(HEAD_BYTES)


def _count(n: int, what: str) -> str:
    """``"no CSV files"``, ``"1 CSV file"``, ``"3 CSV files"``."""
    return f"{n or 'no'} {what}{'' if n == 1 else 's'}"


def _contents(bundle: Bundle) -> str:
    """What a zip or folder that is no export holds, for the error message."""
    unsafe = (f"; {_count(bundle.unsafe, 'member')} with an unsafe or repeated name, "
              "not read") if bundle.unsafe else ""
    if not bundle.names:
        return f"empty {bundle.kind}{unsafe}"
    n_csv = sum(1 for n in bundle.names if n.lower().endswith(".csv"))
    other = len(bundle.names) - n_csv
    return (_count(n_csv, "CSV file") + (f" and {_count(other, 'other file')}" if other else "")
            + unsafe)


def _sensor_logger_table(bundle: Bundle) -> str | None:
    """The accelerometer member of a Sensor-Logger-named bundle whose header is not Sensor
    Logger's (``time,seconds_elapsed,z,y,x``), or ``None`` when the headers are right.

    Only CSV members are checked; a JSON export is left to its reader."""
    from pedsense.recordings.sensor_logger import STREAMS, looks_like_sensor_logger_header

    for key in ("total", "accelerometer"):
        for n in STREAMS[key]:
            name = bundle.find(n)
            if name is None:
                continue
            label = bundle.label(name)
            header = sniff(decode_head(bundle.read(name, HEAD_BYTES), label), label).header
            return None if looks_like_sensor_logger_header(header) else name
    return None


def _accelerometer_names() -> set[str]:
    """Sensor Logger's accelerometer file names (lower case), by which its export is known."""
    from pedsense.recordings.sensor_logger import STREAMS

    return {n.lower() for key in ("total", "accelerometer") for n in STREAMS[key]}


def app_export_format(bundle: Bundle) -> str | None:
    """``"phyphox"`` or ``"sensor-logger"`` when the top of ``bundle`` (a folder or a zip, its
    :attr:`~pedsense.recordings.bundle.Bundle.root` in a zip) is that app's export:
    phyphox's ``meta/time.csv`` or ``meta/device.csv``, or Sensor Logger's accelerometer file
    with its ``time,seconds_elapsed,...`` header. ``None`` otherwise."""
    top = {n.lower() for n in bundle.names}
    if "meta/time.csv" in top or "meta/device.csv" in top:
        return "phyphox"
    if top & _accelerometer_names() and _sensor_logger_table(bundle) is None:
        return "sensor-logger"
    return None


def export_folders(bundle: Bundle) -> list[tuple[str, str]]:
    """The folders below the top of ``bundle`` that are app exports (:func:`app_export_format`),
    outermost ones only, in name order: ``[("exp1/", "phyphox"), ("day/exp2/", "sensor-logger")]``
    (relative to the bundle's top; ``""`` when the top itself is one)."""
    accel = _accelerometer_names()
    candidates: set[str] = set()
    for n in bundle.names:
        parent, _, base = n.rpartition("/")
        base = base.lower()
        if base in ("time.csv", "device.csv") and parent.lower().rpartition("/")[2] == "meta":
            candidates.add(parent[: -len("meta")])
        elif base in accel:
            candidates.add(parent + "/" if parent else "")
    found: list[tuple[str, str]] = []
    for folder in sorted(candidates):
        if any(folder.startswith(f) for f, _ in found):
            continue  # inside an export: part of it
        fmt = app_export_format(bundle.sub(folder) if folder else bundle)
        if fmt is not None:
            found.append((folder, fmt))
    return found


def detect_format(path: str | os.PathLike) -> str:
    """The format of ``path`` (one of :data:`FORMATS` other than ``"auto"``).

    A zip is read as the folder its members sit under (:class:`Bundle`); a zip or folder that
    holds several app exports is no one recording (:class:`RecordingError` naming them)."""
    from pedsense.recordings.phyphox import looks_like_phyphox_header
    from pedsense.recordings.sensor_logger import (
        is_sensor_logger_bundle,
        looks_like_sensor_logger_header,
    )

    path = Path(path)
    if path.is_file() and zipfile.is_zipfile(path) and is_xlsx_zip(path):
        return "xlsx"  # a workbook, also one named .csv
    if path.is_dir() or (path.is_file() and zipfile.is_zipfile(path)):
        bundle = Bundle(path)
        fmt = app_export_format(bundle)
        if fmt is not None:
            return fmt
        exports = export_folders(bundle)
        where = "the zip" if bundle.kind == "zip" else "the folder"
        if len(exports) > 1:
            shown = ", ".join(bundle.root + f for f, _ in exports[:3])
            more = f" and {len(exports) - 3} more" if len(exports) > 3 else ""
            raise RecordingError(
                f"{path}: holds {len(exports)} app exports ({shown}{more}), not one recording; "
                f"read one export at a time, or ingest {where} (one recording per export)"
            )
        if exports and exports[0][1] == "sensor-logger":
            return "sensor-logger"  # found by its file names, in a folder below the top
        hint = ""
        if is_sensor_logger_bundle(bundle):
            name = _sensor_logger_table(bundle)
            if name is None:
                return "sensor-logger"
            # a file named like Sensor Logger's, without its header: some other app's folder
            hint = f"; {PurePosixPath(name).name} has no Sensor Logger header"
        tables = [n for n in bundle.names if n.lower().endswith((".csv", ".txt"))]
        if bundle.kind == "zip" and len(tables) == 1 and not bundle.unsafe:
            head = decode_head(bundle.read(tables[0], HEAD_BYTES), bundle.label(tables[0]))
            first = next((ln for ln in head.splitlines() if ln.strip()), "")
            return "pedsense-csv" if looks_like_pedsense_csv(first) else "csv"
        if hint and len(tables) <= 5:
            hint += "; read one file itself: " + ", ".join(PurePosixPath(n).name for n in tables)
        if exports:  # a phyphox export beside other files
            hint += (f"; the phyphox export in it is {bundle.root + exports[0][0]}: read that "
                     f"folder alone, or ingest {where}")
        raise RecordingError(
            f"{path}: not a recognised export ({_contents(bundle)}; "
            f"expected phyphox meta/ or Sensor Logger Accelerometer.csv{hint})"
        )
    # by content, not by name: a table named .json or .xlsx is read as the table it is
    raw = _head(path)
    if starts_like_json(raw):
        decode_head(raw, str(path))
        return "sensor-logger"
    text = decode_head(raw, str(path))
    first = next((ln for ln in text.splitlines() if ln.strip()), "")
    if looks_like_pedsense_csv(first):
        return "pedsense-csv"
    dialect = sniff(text, str(path))
    if looks_like_phyphox_header(dialect.header):
        return "phyphox"
    if looks_like_sensor_logger_header(dialect.header):
        return "sensor-logger"
    return "csv"


def _read_csv(path: Path, column: str | None) -> Recording:
    from pedsense.recordings.generic_csv import read_generic_csv, read_generic_table
    from pedsense.recordings.tabular import read_table

    if path.is_file() and zipfile.is_zipfile(path):
        bundle = Bundle(path)
        tables = [n for n in bundle.names if n.lower().endswith((".csv", ".txt"))]
        if len(tables) != 1 or bundle.unsafe:
            unsafe = f" and {bundle.unsafe} with an unsafe or repeated name" if bundle.unsafe else ""
            raise RecordingError(
                f"{path}: expected one CSV in the zip, found {len(tables)}{unsafe}"
            )
        raw = bundle.read(tables[0])
        label = bundle.label(tables[0])
        dialect = sniff(decode_head(raw[:HEAD_BYTES], label), label)
        import io

        notes: list[str] = []
        cols = read_table(
            io.BytesIO(raw),
            dialect,
            label,
            n_columns=len(dialect.header) if dialect.header else None,
            notes=notes,
        )
        names = (
            list(dialect.header) if dialect.header and len(dialect.header) == len(cols) else None
        )
        return read_generic_table(cols, names, label, column,
                                  extra_metadata={"notes": notes} if notes else None)
    if path.is_dir():
        raise RecordingError(f"{path}: is a folder; the csv format needs one file")
    label = str(path)
    dialect = sniff(decode_head(_head(path), label), label)
    return read_generic_csv(str(path), dialect, label, column)


def _pick_column(recs: list[Recording], path: Path, column: str | None) -> Recording:
    if column is None:
        if len(recs) > 1:
            names = ", ".join(r.metadata["column"] for r in recs)
            raise RecordingError(Message(
                f"{path}: several pedestrian columns ({names}); choose one with ",
                Parameter("column"),
            ))
        return recs[0]
    names = [str(r.metadata["column"]) for r in recs]
    spec = column.strip().lower()
    for r, name in zip(recs, names, strict=True):
        if name.lower() == spec:
            return r
    if spec.isdigit() and 1 <= int(spec) <= len(recs):
        return recs[int(spec) - 1]
    # a short name: the start of a column name up to one of its "_" (pedestrian_2 is
    # pedestrian_2_acceleration_mps2, and not pedestrian_20_...)
    hits = [r for r, name in zip(recs, names, strict=True) if name.lower().startswith(spec + "_")]
    if len(hits) == 1:
        return hits[0]
    problem = f"column {column!r} is ambiguous" if hits else f"no column {column!r}"
    raise RecordingError(
        f"{path}: {problem} (available: {', '.join(names)}; or 1..{len(recs)})"
    )


def read_recordings(path: str | os.PathLike, format: str = "auto") -> list[Recording]:
    """Every record in ``path``: one per pedestrian column of a pedsense CSV, else one."""
    path = Path(path)
    fmt = _check(path, format)
    if fmt == "pedsense-csv":
        return [check_analysable(r) for r in _guard(path, lambda: _read_pedsense(path))]
    return [read_recording(path, format=fmt)]


def _read_pedsense(path: Path) -> list[Recording]:
    """A pedsense CSV, also one zipped (the zip's one table, with its JSON sidecar when the
    zip holds one beside it): every pedestrian column."""
    if not (path.is_file() and zipfile.is_zipfile(path)):
        return read_pedsense_csv(path)
    import tempfile

    bundle = Bundle(path)
    tables = [n for n in bundle.names if n.lower().endswith((".csv", ".txt"))]
    if len(tables) != 1 or bundle.unsafe:
        raise RecordingError(f"{path}: expected one pedsense CSV in the zip, found {len(tables)}")
    name = tables[0]
    side = str(PurePosixPath(name).with_suffix(".json"))
    label, side_label = bundle.label(name), bundle.label(side)
    with tempfile.TemporaryDirectory(prefix="pedsense-") as tmp:
        p = Path(tmp) / (PurePosixPath(name).name or "recording.csv")
        p.write_bytes(bundle.read(name))
        if side in bundle.names:
            p.with_suffix(".json").write_bytes(bundle.read(side))
        try:
            recs = read_pedsense_csv(p)
        except RecordingError as exc:  # name the members, not the temporary copies
            text = str(exc).replace(str(p.with_suffix(".json")), side_label)
            raise RecordingError(text.replace(str(p), label)) from None
    return [replace(r, provenance={**r.provenance, "source": label}) for r in recs]


def _check(path: Path, format: str) -> str:
    if format not in FORMATS:
        raise RecordingError(
            f"{path}: unknown format {format!r} (choose from {', '.join(FORMATS)})"
        )
    if not path.exists():
        raise RecordingError(f"{path}: no such file or folder")
    special = special_file_kind(path)
    if special is not None:
        raise RecordingError(
            f"{path}: is {special}, not a regular file or a folder; a recording is read from a "
            "file, a zip or an export folder"
        )
    if path.is_file() and path.stat().st_size == 0:
        raise RecordingError(f"{path}: file is empty")
    if path.is_file() and _head(path)[:4] == b"PK\x03\x04" and not zipfile.is_zipfile(path):
        raise RecordingError(
            f"{path}: corrupt or truncated zip archive (its end is missing); copy or export it again"
        )
    if path.is_file() and path.suffix.lower() == ".json":
        problem = _sidecar_problem(path)
        if problem is not None:
            raise RecordingError(f"{path}: {problem}")
    if format == "auto":
        return _guard(path, lambda: detect_format(path))
    return format


#: A pedsense sidecar is a few kB; a JSON larger than this is not parsed to check for one.
_SIDECAR_MAX_BYTES = 8 << 20


def _sidecar_problem(path: Path) -> str | None:
    """Why the ``.json`` file ``path`` is no recording but the sidecar of a pedsense CSV (which
    the CSV's reader finds beside it), or ``None``: when a pedsense CSV of the same name is
    beside it, or when it holds what ``pedsense simulate`` writes there (an object with
    ``scenario`` and ``truth``, not Sensor Logger's ``data`` or ``sensor`` records)."""
    csv_path = path.with_suffix(".csv")
    if csv_path.is_file() and special_file_kind(csv_path) is None:
        try:
            text = decode_head(_head(csv_path), str(csv_path))
        except RecordingError:
            text = ""
        first = next((ln for ln in text.splitlines() if ln.strip()), "")
        if looks_like_pedsense_csv(first):
            return (f"is the JSON sidecar of {csv_path.name} (a pedsense CSV), not a recording; "
                    f"read {csv_path} instead (its sidecar is found beside it)")
    if path.stat().st_size > _SIDECAR_MAX_BYTES or _head(path).lstrip()[:1] != b"{":
        return None
    try:
        doc = json.loads(path.read_bytes().decode("utf-8-sig"))
    except (UnicodeError, ValueError, RecursionError):
        return None  # not JSON: left to the reader's own message
    if not is_simulation_sidecar(doc):
        return None
    what = "is the JSON sidecar of a pedsense simulation (its scenario and truth), not a recording"
    files = doc.get("files")
    named = [str(f) for f in files if isinstance(f, str)] if isinstance(files, list) else []
    beside = [path.with_name(Path(f).name) for f in named]
    beside = [p for p in beside if p.is_file()] or ([csv_path] if csv_path.is_file() else [])
    if beside:
        return f"{what}; read the recording beside it: {' or '.join(str(p) for p in beside[:4])}"
    return (f"{what}, and no CSV of its name ({csv_path.name}) is beside it; read the CSV "
            "that pedsense simulate wrote with it")


def _guard(path: Path, fn):  # noqa: ANN001, ANN202 - tiny internal wrapper
    """Run a reader; parse-level exceptions from the libraries become RecordingError."""
    try:
        return fn()
    except RecordingError:
        raise
    except (
        ValueError,
        UnicodeError,
        OverflowError,
        zipfile.BadZipFile,
        zlib.error,
        EOFError,
        csv.Error,
        json.JSONDecodeError,
    ) as exc:
        detail = str(exc).strip().splitlines()[0][:120] if str(exc).strip() else type(exc).__name__
        raise RecordingError(f"{path}: cannot read ({detail})") from exc


def read_recording(
    path: str | os.PathLike, format: str = "auto", column: str | None = None
) -> Recording:
    """Read ``path`` (file, zip or export folder) and return its vertical acceleration.

    Parameters
    ----------
    path
        The recording.
    format
        One of :data:`FORMATS`; ``"auto"`` detects it from the content.
    column
        For a multi-column pedsense CSV, the pedestrian column (name or 1-based
        index among the pedestrian columns). For a generic CSV, the vertical
        column or three comma-separated axis columns, by name or by 1-based
        position in the file, counting the time column (so in ``time,ax,ay,az``
        ``az`` is column 4); the time column itself cannot be chosen.

    Raises
    ------
    RecordingError
        The file is missing, malformed, unsupported, its clock cannot be trusted,
        or its values are not a phone accelerometer's or too short to analyse
        (:mod:`pedsense.recordings.plausibility`).
    """
    return check_analysable(_read_one(Path(path), format, column))


def _read_one(path: Path, format: str, column: str | None) -> Recording:
    fmt = _check(path, format)
    if fmt == "pedsense-csv":
        return _pick_column(_guard(path, lambda: _read_pedsense(path)), path, column)
    if column is not None and fmt != "csv":
        raise RecordingError(Message(
            f"{path}: ", Parameter("column"), " applies to pedsense and generic CSV files, not "
            f"to {fmt} exports (their axes are found from the headers; force ",
            Parameter("format", "csv"), " to pick columns yourself)",
        ))
    if fmt == "phyphox" or fmt == "xlsx":
        from pedsense.recordings.phyphox import read_phyphox, read_phyphox_xlsx

        if fmt == "xlsx" or (path.is_file() and is_xlsx_zip(path)):
            return _guard(path, lambda: read_phyphox_xlsx(path))
        return _guard(path, lambda: read_phyphox(path))
    if fmt == "sensor-logger":
        from pedsense.recordings.sensor_logger import read_sensor_logger

        return _guard(path, lambda: read_sensor_logger(path))
    try:
        rec = _guard(path, lambda: _read_csv(path, column))
    except TableShapeError as exc:
        # a text file (notes, a letter) fails the CSV parser with a parser's complaint
        # ("rows have more fields than the header"); the probe says what it plainly is
        why = _plainly_not_a_recording(path)
        if why is None:
            raise
        raise RecordingError(f"{path}: {why}") from exc
    note = _orphaned_sidecar_note(path)
    if note is not None:
        rec.metadata["notes"] = [*rec.metadata.get("notes", ()), note]
    return rec


def _orphaned_sidecar_note(path: Path) -> str | None:
    """A note when a CSV read as a generic table has a pedsense sidecar beside it: a pedsense
    CSV re-saved by a spreadsheet (``;`` and decimal commas) is read right as a generic CSV,
    but its sidecar's activity, mass and start time were dropped without a word."""
    side = path.with_suffix(".json")
    if path.suffix.lower() != ".csv" or not side.is_file():
        return None
    try:
        if side.stat().st_size > _SIDECAR_MAX_BYTES:
            return None
        doc = json.loads(side.read_text(encoding="utf-8-sig"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError, RecursionError):
        return None
    if not (isinstance(doc, dict) and (is_simulation_sidecar(doc)
                                       or isinstance(doc.get("pedestrians"), list))):
        return None
    return (f"{side.name} beside it is a pedsense sidecar, but {path.name} is not in "
            "pedsense's CSV format (re-saved by a spreadsheet?), so it was read as a generic "
            "CSV and the sidecar's activity, mass and start time were not used: give them as "
            "options, or write the file back as pedsense's CSV")


def _plainly_not_a_recording(path: Path) -> str | None:
    """:func:`pedsense.recordings.probe.not_a_recording` for a regular file, run only once it
    failed to read (``None``: it may be a damaged recording; its reader's error stands)."""
    from pedsense.recordings.probe import not_a_recording

    return not_a_recording(path, str(path)) if path.is_file() else None
