"""phyphox exports: CSV (any separator, decimal point or comma), zip with ``meta/``, xlsx.

Headers are matched by pattern, not by exact string: ``"Time (s)"``,
``"Acceleration x (m/s^2)"`` (with g), ``"Linear Acceleration x (m/s^2)"``
(without g), multi-sensor ``"X (m/s^2)"``, and ``m/s²``. A zip export holds the
data set plus ``meta/device.csv`` (``"property","value"``) and ``meta/time.csv``
(``"event","experiment time","system time","system time text"``): the START and
PAUSE rows map experiment time onto the system clock, so a pause becomes a gap,
and the first START gives the absolute start time. iOS phyphox already uses
Android's sign, so no flip is applied.
"""

from __future__ import annotations

import csv
import datetime as _dt
import io
import re
from pathlib import Path, PurePosixPath
from typing import Any

import numpy as np

from pedsense.errors import Message, Parameter, RecordingError
from pedsense.recordings.assemble import (
    build_recording,
    interpolate_stream,
    stream_coverage_problem,
)
from pedsense.recordings.bundle import Bundle
from pedsense.recordings.generic_csv import acceleration_unit_kind
from pedsense.recordings.recording import Recording
from pedsense.recordings.tabular import (
    HEAD_BYTES,
    Dialect,
    decode_head,
    is_xlsx_zip,
    numeric_column,
    read_table,
    sniff,
)

_TIME = re.compile(r"^\s*(experiment\s+)?time\s*\((s|ms)\)", re.I)
_AXIS = re.compile(
    r"^\s*(?P<kind>linear\s+acceleration|acceleration|gravity|)\s*(?P<axis>[xyz])\s*\((?P<unit>[^)]*)\)",
    re.I,
)


def looks_like_phyphox_header(names: tuple[str, ...] | list[str] | None) -> bool:
    """A header with a ``Time (s)`` column and ``x/y/z (unit)`` columns in an acceleration
    unit (m/s^2 or g): positions ``x (m)`` or a magnetometer's ``X (µT)`` are no phyphox
    acceleration export (the generic CSV reader then judges the columns by their names)."""
    if not names:
        return False
    has_time = any(_TIME.match(n) for n in names)
    axes = {m.group("axis").lower() for n in names
            if (m := _AXIS.match(n)) and acceleration_unit_kind(m.group("unit")) is not None}
    return has_time and axes >= {"x", "y", "z"}


def parse_table_bytes(
    raw: bytes, label: str, notes: list[str] | None = None
) -> tuple[Dialect, list[np.ndarray]]:
    """Sniff and parse a phyphox CSV member (a note on a dropped cut-off last line to ``notes``)."""
    dialect = sniff(decode_head(raw[:HEAD_BYTES], label), label)
    if dialect.header is None:
        raise RecordingError(f"{label}: no header row; not a phyphox export")
    cols = read_table(io.BytesIO(raw), dialect, label, n_columns=len(dialect.header), notes=notes)
    return dialect, cols


def _axes(
    names: tuple[str, ...], label: str
) -> tuple[int, dict[str, dict[str, int]], dict[str, str]]:
    t_idx = next((i for i, n in enumerate(names) if _TIME.match(n)), None)
    if t_idx is None:
        raise RecordingError(f"{label}: no 'Time (s)' column (header: {', '.join(names)[:80]})")
    # Columns are grouped by kind and unit, the first of each axis kept: a multi-sensor
    # export names its accelerometer "X (m/s^2)" and its magnetometer "X (µT)", which must not
    # take the accelerometer's place.
    axes: dict[tuple[str, str], dict[str, int]] = {}
    unit_of: dict[tuple[str, str], str] = {}
    for i, n in enumerate(names):
        m = _AXIS.match(n)
        if not m:
            continue
        kind, unit = m.group("kind").lower().strip() or "sensor", m.group("unit")
        key = (kind, acceleration_unit_kind(unit) or unit.strip().lower())
        axes.setdefault(key, {}).setdefault(m.group("axis").lower(), i)
        unit_of.setdefault(key, unit)
    axes = {k: v for k, v in axes.items() if set(v) >= {"x", "y", "z"}}
    other = sorted({unit_of[k] for k in axes if acceleration_unit_kind(unit_of[k]) is None})
    groups: dict[str, dict[str, int]] = {}
    units: dict[str, str] = {}
    for key, idx in axes.items():
        if acceleration_unit_kind(unit_of[key]) is not None and key[0] not in groups:
            groups[key[0]], units[key[0]] = idx, unit_of[key]
    if not groups and other:
        raise RecordingError(
            f"{label}: the x/y/z columns are in {', '.join(repr(u) for u in other)}, not an "
            "acceleration unit (m/s^2 or g)"
        )
    if not groups:
        raise RecordingError(
            f"{label}: no x/y/z acceleration columns (header: {', '.join(names)[:80]})"
        )
    return t_idx, groups, units


def read_meta(
    bundle: Bundle, notes: list[str] | None = None
) -> tuple[dict[str, str], list[tuple[str, float, float, str]]]:
    """``meta/device.csv`` properties and ``meta/time.csv`` events (event, experiment s, system s, text)."""
    device: dict[str, str] = {}
    events: list[tuple[str, float, float, str]] = []
    dname = bundle.find("meta/device.csv")
    if dname:
        raw = bundle.read(dname)
        label = bundle.label(dname)
        dia = sniff(decode_head(raw[:HEAD_BYTES], label), label)
        delim = dia.sep if dia.sep != r"\s+" else " "
        rows = list(csv.reader(io.StringIO(decode_head(raw, label)), delimiter=delim))
        for parts in rows[dia.skip_rows :]:
            if len(parts) >= 2 and parts[0].strip():
                device[parts[0].strip()] = parts[1].strip()
    tname = bundle.find("meta/time.csv")
    if tname:
        label = bundle.label(tname)
        try:
            events = check_events(_time_events(bundle.read(tname), label, notes), label, notes)
        except RecordingError as exc:  # an empty, binary or cut table: the clock alone is lost
            if notes is not None:
                notes.append(f"{exc}; its clock is ignored: {CLOCK_LOST}")
            events = []
    return device, events


#: What a record whose phyphox clock (``meta/time.csv``) cannot be trusted keeps and loses.
CLOCK_LOST = ("the record keeps the experiment time, has no start time, and its pauses (if "
              "any) are not gaps")


def _time_events(raw: bytes, label: str,
                 notes: list[str] | None) -> list[tuple[str, float, float, str]]:
    """The rows of ``meta/time.csv`` as (event, experiment s, system s, text); a table that is
    not one raises :class:`RecordingError` naming ``label``."""
    dia = sniff(decode_head(raw[:HEAD_BYTES], label), label)
    cols = read_table(
        io.BytesIO(raw), dia, label, n_columns=len(dia.header) if dia.header else None,
        notes=notes,
    )
    if len(cols) < 3:
        raise RecordingError(f"{label}: expected event, experiment time and system time columns")
    ev = cols[0]
    texts = cols[3] if len(cols) > 3 else np.array([""] * len(ev), dtype=object)
    events = []
    for k in range(len(ev)):
        try:
            events.append((str(ev[k]).strip().upper(), float(cols[1][k]), float(cols[2][k]),
                           str(texts[k])))
        except (TypeError, ValueError) as exc:
            raise RecordingError(f"{label}: row {k + 1} is not event, time, time") from exc
    return events


#: The events of ``meta/time.csv`` that pedsense understands.
EVENTS = ("START", "PAUSE")


def _clock_time(system_s: float) -> bool:
    """True for a system time that is a date: seconds after 1970, before the year 10000."""
    if not (np.isfinite(system_s) and system_s > 0):
        return False
    try:
        _dt.datetime.fromtimestamp(system_s, tz=_dt.UTC)
    except (OverflowError, OSError, ValueError):
        return False
    return True


def check_events(
    events: list[tuple[str, float, float, str]], label: str, notes: list[str] | None
) -> list[tuple[str, float, float, str]]:
    """The clock events (``meta/time.csv`` rows) that can be trusted; a note for each problem.

    A row whose event is neither START nor PAUSE is ignored. A START or PAUSE row whose
    experiment time is not a finite number >= 0, or whose system time is not a date (a
    positive number of seconds since 1970, e.g. not NaN, 1e300 or negative), or a START whose
    system time is earlier than the previous START's plus the experiment time since it (the
    phone's clock was set back during a pause: the samples would run backwards), makes the
    whole clock untrustworthy: no event is kept, so the record keeps the experiment time, has no
    start time, and its pauses (if any) are not shown as gaps. Without a START row the same
    holds. The notes (appended to ``notes``, the reader's ``metadata["notes"]``) name
    ``label`` and the row.
    """
    said: list[str] = []
    kept: list[tuple[str, float, float, str]] = []
    broken = None
    for k, ev in enumerate(events):
        name, exp_s, sys_s = ev[0], ev[1], ev[2]
        if name not in EVENTS:
            said.append(f"{label}: data row {k + 1} has the event {name[:20]!r}, not START or "
                        "PAUSE: ignored")
            continue
        if broken is None and not (np.isfinite(exp_s) and exp_s >= 0):
            broken = (k, name, "experiment time", exp_s, "not a time >= 0 s")
        elif broken is None and not _clock_time(sys_s):
            broken = (k, name, "system time", sys_s, "not a date (seconds since 1970)")
        kept.append(ev)
    if broken is None:
        broken = _clock_going_back(events)
    lost = f"its clock is ignored: {CLOCK_LOST}"
    if broken is not None:
        k, name, what, value, why = broken
        said.append(f"{label}: data row {k + 1} ({name}) has the {what} {value:.6g}, {why}; "
                    f"{lost}")
        kept = []
    elif events and not any(ev[0] == "START" for ev in kept):
        said.append(f"{label}: no START row; {lost}")
        kept = []
    if notes is not None:
        notes.extend(said)
    return kept


#: How far (s) a START's system time may lie before the previous START's plus the experiment
#: time since it: phyphox writes system times to the millisecond.
CLOCK_BACK_TOLERANCE_S = 1e-3


def _clock_going_back(
    events: list[tuple[str, float, float, str]],
) -> tuple[int, str, str, float, str] | None:
    """The first START row (index, then as :func:`check_events`'s ``broken``) that sets the
    system clock back against the START before it in experiment time, or ``None``."""
    starts = sorted((e, k, s) for k, (name, e, s, _) in enumerate(events) if name == "START")
    for (e0, _, s0), (e1, k, s1) in zip(starts, starts[1:], strict=False):
        back = (s0 + (e1 - e0)) - s1
        if back > CLOCK_BACK_TOLERANCE_S:
            return (k, "START", "system time", s1,
                    f"{back:.3g} s earlier than the START before it plus the experiment time "
                    "since (the phone's clock was set back)")
    return None


def experiment_to_system_time(
    t_exp: np.ndarray, events: list[tuple[str, float, float, str]]
) -> np.ndarray | None:
    """Map experiment time onto the system clock with the START rows (pauses become gaps).

    Each sample belongs to the last START at or before its experiment time;
    its system time is that START's system time plus the experiment time since
    it. Returns seconds since the first START, or ``None`` without START rows.
    """
    starts = [
        (e, s) for name, e, s, _ in events if name == "START" and np.isfinite(e) and np.isfinite(s)
    ]
    if not starts:
        return None
    starts.sort()
    e = np.array([x[0] for x in starts])
    s = np.array([x[1] for x in starts])
    k = np.searchsorted(e, t_exp, side="right") - 1
    k = np.clip(k, 0, len(e) - 1)
    return (s[k] - s[0]) + (t_exp - e[k])


def _device_name(device: dict[str, str]) -> str | None:
    low = {k.lower(): v for k, v in device.items()}
    brand = low.get("devicebrand") or low.get("devicemanufacturer") or ""
    model = low.get("devicemodel") or low.get("model") or ""
    name = " ".join(p for p in (brand, model) if p).strip()
    return name or None


def _pick_data_member(bundle: Bundle) -> list[str]:
    cands = [
        n
        for n in bundle.names
        if n.lower().endswith((".csv", ".txt")) and PurePosixPath(n).parts[0].lower() != "meta"
    ]
    if not cands:
        raise RecordingError(f"{bundle.path}: no data CSV in the phyphox export")

    def rank(n: str) -> int:
        low = PurePosixPath(n).name.lower()
        if "linear" in low:
            return 2
        if "gravity" in low:
            return 3
        if "acc" in low or "raw data" in low:
            return 0
        return 1

    return sorted(cands, key=rank)


def _time_scale(name: str) -> float:
    """Seconds per unit of a time column named ``Time (s)`` or ``Time (ms)``."""
    return 1e-3 if "ms" in name.lower().split("(")[-1] else 1.0


def _from_columns(
    names: tuple[str, ...],
    cols: list[np.ndarray],
    label: str,
    source: str,
    device: dict[str, str],
    events: list[tuple[str, float, float, str]],
    extra_gravity: tuple[np.ndarray, np.ndarray, str] | None,
    reader: str,
    notes: list[str] | None = None,
) -> Recording:
    t_idx, groups, units = _axes(names, label)
    tcol = np.asarray(cols[t_idx], float) * _time_scale(names[t_idx])
    if "acceleration" in groups:
        kind, key = "total", "acceleration"
    elif "sensor" in groups:
        kind, key = "linear", "sensor"  # promoted to total if it carries gravity
    elif "linear acceleration" in groups:
        kind, key = "linear", "linear acceleration"
    else:
        raise RecordingError(f"{label}: only gravity columns, no acceleration")
    idx = groups[key]
    acc = np.column_stack([numeric_column(cols[idx[a]], label, names[idx[a]]) for a in "xyz"])
    gravity = None
    if "gravity" in groups:
        gi = groups["gravity"]
        gravity = np.column_stack([numeric_column(cols[gi[a]], label, names[gi[a]]) for a in "xyz"])
    unused: list[str] = []
    if "gravity" not in groups and extra_gravity is not None:
        gt, gv, glabel = extra_gravity
        why = stream_coverage_problem(tcol[tcol >= 0], gt, gv)
        if why is None:
            gravity = interpolate_stream(tcol, gt, gv)
        else:
            unused.append(f"{glabel}: the gravity stream {why}")
    meta: dict[str, Any] = {"format": "phyphox", "device": _device_name(device)}
    if device:
        meta["device_properties"] = dict(device)
    t = tcol
    sys_t = experiment_to_system_time(tcol, events) if events else None
    if sys_t is not None:
        t = sys_t
        first = next((ev for ev in events if ev[0] == "START"), None)
        if first is not None and np.isfinite(first[2]) and first[2] > 0:
            try:
                start = _dt.datetime.fromtimestamp(first[2], tz=_dt.UTC)
                meta["start_time_utc"] = start.isoformat()
            except (OverflowError, OSError, ValueError):
                pass
        meta["pauses"] = sum(1 for ev in events if ev[0] == "PAUSE")
    meta["columns"] = {"time": names[t_idx], "acceleration": [names[idx[a]] for a in "xyz"]}
    if notes:
        meta["notes"] = list(notes)
    unit = acceleration_unit_kind(units.get(key, ""))
    return build_recording(
        t,
        acc,
        source=source,
        kind=kind,
        metadata=meta,
        gravity=gravity,
        units=unit,
        drop_negative_times=True,
        reader=reader,
        unused_streams=unused,
    )


def read_phyphox(path: str | Path) -> Recording:
    """Read a phyphox CSV file, zip export, export folder or xlsx workbook."""
    path = Path(path)
    if path.is_file() and is_xlsx_zip(path):
        return read_phyphox_xlsx(path)
    bundle = Bundle(path)
    device: dict[str, str] = {}
    events: list[tuple[str, float, float, str]] = []
    notes: list[str] = []
    if bundle.kind != "file":
        device, events = read_meta(bundle, notes)
    members = _pick_data_member(bundle) if bundle.kind != "file" else [bundle.names[0]]
    gravity = None
    gname = next((m for m in members if "gravity" in PurePosixPath(m).name.lower()), None)
    if gname is not None and len(members) > 1:
        gd, gcols = parse_table_bytes(bundle.read(gname), bundle.label(gname), notes)
        assert gd.header is not None
        gt, ggroups, _ = _axes(gd.header, bundle.label(gname))
        grp = next(iter(ggroups.values()))
        gravity = (
            np.asarray(gcols[gt], float) * _time_scale(gd.header[gt]),
            np.column_stack([np.asarray(gcols[grp[a]], float) for a in "xyz"]),
            bundle.label(gname),
        )
    data = members[0]
    label = bundle.label(data)
    dialect, cols = parse_table_bytes(bundle.read(data), label, notes)
    assert dialect.header is not None
    return _from_columns(dialect.header, cols, label, str(path), device, events, gravity, "phyphox",
                         notes)


def read_phyphox_xlsx(path: str | Path) -> Recording:
    """Read a phyphox xlsx export (needs openpyxl): the data sheet plus metadata sheets if present."""
    path = Path(path)
    try:
        import openpyxl
    except ImportError as exc:  # pragma: no cover - depends on the environment
        raise RecordingError(
            f"{path}: reading xlsx needs openpyxl (pip install pedsense[xlsx])"
        ) from exc
    import zipfile

    if not zipfile.is_zipfile(path):
        raise RecordingError(
            Message(f"{path}: not an xlsx workbook (an xlsx file is a zip archive, this one is "
                    "not); a text table is read with ", Parameter("format", "auto"))
        )
    fh = open(path, "rb")  # a handle, so that a workbook named .csv is read too
    try:
        wb = openpyxl.load_workbook(fh, read_only=True, data_only=True)
    except Exception as exc:  # openpyxl raises many unrelated types for damaged files
        fh.close()
        raise RecordingError(
            f"{path}: not a readable xlsx workbook ({type(exc).__name__})"
        ) from exc
    try:
        data_sheet = None
        device: dict[str, str] = {}
        events: list[tuple[str, float, float, str]] = []
        notes: list[str] = []
        for ws in wb.worksheets:
            rows = ws.iter_rows(values_only=True)
            first = next(rows, None)
            if first is None:
                continue
            header = tuple("" if c is None else str(c) for c in first)
            title = ws.title.lower()
            if "meta" in title and "device" in title:
                for r in rows:
                    if r and r[0] is not None and len(r) > 1:
                        device[str(r[0])] = "" if r[1] is None else str(r[1])
            elif "meta" in title and "time" in title:
                for r in rows:
                    if r and len(r) >= 3 and r[0] is not None:
                        events.append(
                            (
                                str(r[0]).strip().upper(),
                                _cell_float(r[1]),
                                _cell_float(r[2]),
                                str(r[3] if len(r) > 3 else ""),
                            )
                        )
                events = check_events(events, f"{path}:{ws.title}", notes)
            elif data_sheet is None and looks_like_phyphox_header(header):
                body = [r for r in rows if r is not None and any(c is not None for c in r)]
                data_sheet = (header, body)
        if data_sheet is None:
            raise RecordingError(f"{path}: no sheet with 'Time (s)' and x/y/z acceleration columns")
        header, body = data_sheet
        if not body:
            raise RecordingError(f"{path}: the data sheet has no rows")
        n = len(header)
        arr = np.full((len(body), n), np.nan)
        for i, r in enumerate(body):
            for j in range(min(n, len(r))):
                c = r[j]
                if isinstance(c, (int, float)) and not isinstance(c, bool):
                    arr[i, j] = c
                elif isinstance(c, str):
                    try:
                        arr[i, j] = float(c.replace(",", "."))
                    except ValueError:
                        arr[i, j] = np.nan
        cols = [arr[:, j] for j in range(n)]
    finally:
        wb.close()
        fh.close()
    return _from_columns(header, cols, str(path), str(path), device, events, None, "phyphox",
                         notes)


def _cell_float(c: Any) -> float:
    """A workbook cell as a float (NaN when it is empty or not a number)."""
    if isinstance(c, bool) or c is None:
        return float("nan")
    try:
        return float(c)
    except (TypeError, ValueError):
        return float("nan")
