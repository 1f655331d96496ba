"""Sensor Logger exports (Kelvin Choi's app): a folder or zip of CSVs, or the JSON export.

Streams used: ``TotalAcceleration.csv`` (with gravity), ``Accelerometer.csv``
(gravity removed on Android), ``Gravity.csv``, ``Orientation.csv``
(``qx,qy,qz,qw``) and ``Metadata.csv`` (``platform``, ``sampleRateMs``,
``standardisation``). Axis columns come as ``time,seconds_elapsed,z,y,x`` with
``time`` in UTC nanoseconds. On iOS every axis is sign-flipped relative to
Android unless the export was standardised; readers flip it back. The JSON
export is a list of records ``{"sensor": ..., "time": "<ns>", "seconds_elapsed":
..., "x": ...}`` whose numbers may be strings.
"""

from __future__ import annotations

import io
import json
import zipfile
from pathlib import Path
from typing import Any

import numpy as np

from pedsense.errors import RecordingError
from pedsense.recordings.assemble import (
    align_quaternions,
    build_recording,
    interpolate_stream,
    stream_coverage_problem,
)
from pedsense.recordings.bundle import Bundle
from pedsense.recordings.recording import Recording
from pedsense.recordings.tabular import (
    HEAD_BYTES,
    decode_head,
    numeric_column,
    read_table,
    sniff,
    starts_like_json,
)

STREAMS = {
    "total": ("TotalAcceleration.csv", "AccelerometerTotal.csv"),
    "accelerometer": ("Accelerometer.csv",),
    "gravity": ("Gravity.csv",),
    "orientation": ("Orientation.csv",),
    "metadata": ("Metadata.csv",),
}
_JSON_NAMES = {
    "totalacceleration": "total",
    "accelerometer": "accelerometer",
    "gravity": "gravity",
    "orientation": "orientation",
    "metadata": "metadata",
}


def _starts_like_json(path: Path) -> bool:
    with open(path, "rb") as fh:
        return starts_like_json(fh.read(HEAD_BYTES))


def looks_like_sensor_logger_header(names: tuple[str, ...] | list[str] | None) -> bool:
    """``time,seconds_elapsed,...`` with x/y/z or quaternion columns."""
    if not names:
        return False
    low = [n.strip().lower() for n in names]
    return "seconds_elapsed" in low and (
        {"x", "y", "z"} <= set(low) or {"qx", "qy", "qz", "qw"} <= set(low)
    )


def is_sensor_logger_bundle(bundle: Bundle) -> bool:
    """True when a folder/zip holds Sensor Logger's accelerometer files."""
    return any(bundle.find(n) for key in ("total", "accelerometer") for n in STREAMS[key])


Stream = dict[str, np.ndarray]


def _table(raw: bytes, label: str, notes: list[str] | None = None) -> Stream:
    dialect = sniff(decode_head(raw[:HEAD_BYTES], label), label)
    if dialect.header is None:
        raise RecordingError(f"{label}: no header row; not a Sensor Logger file")
    cols = read_table(io.BytesIO(raw), dialect, label, n_columns=len(dialect.header), notes=notes)
    return {n.strip().lower(): c for n, c in zip(dialect.header, cols, strict=True)}


def _metadata_table(raw: bytes, label: str) -> dict[str, str]:
    import csv

    rows = list(csv.reader(io.StringIO(decode_head(raw, label))))
    rows = [r for r in rows if any(c.strip() for c in r)]
    if len(rows) < 2:
        return {}
    return {k.strip().lower(): v.strip() for k, v in zip(rows[0], rows[1], strict=False)}


def _truthy(v: Any) -> bool:
    return str(v).strip().lower() in ("true", "1", "yes", "on", "standardised", "standardized")


def _clock(stream: Stream, label: str, origin_ns: int | None) -> tuple[np.ndarray, int | None]:
    """Seconds since the recording start, from ``time`` (ns, exact) or ``seconds_elapsed``."""
    if "time" in stream and stream["time"].dtype != object:
        tns = stream["time"]
        if np.issubdtype(tns.dtype, np.integer):
            if origin_ns is None:
                if "seconds_elapsed" in stream and stream["seconds_elapsed"].dtype != object:
                    se = np.asarray(stream["seconds_elapsed"], float)
                    ok = np.isfinite(se)
                    origin_ns = (
                        int(np.median(tns[ok] - np.round(se[ok] * 1e9).astype(np.int64)))
                        if ok.any()
                        else int(tns[0])
                    )
                else:
                    origin_ns = int(tns[0])
            return (tns - origin_ns).astype(float) * 1e-9, origin_ns
    if "seconds_elapsed" in stream and stream["seconds_elapsed"].dtype != object:
        return np.asarray(stream["seconds_elapsed"], float), origin_ns
    if "time" in stream and stream["time"].dtype != object:
        t = np.asarray(stream["time"], float)
        return (t - t[0]) * 1e-9, origin_ns
    raise RecordingError(f"{label}: no numeric 'time' or 'seconds_elapsed' column")


def _xyz(stream: Stream, label: str, keys: tuple[str, ...] = ("x", "y", "z")) -> np.ndarray:
    missing = [k for k in keys if k not in stream]
    if missing:
        raise RecordingError(f"{label}: missing column(s) {', '.join(missing)}")
    return np.column_stack([numeric_column(stream[k], label, k) for k in keys])


def _json_streams(raw: bytes, label: str) -> tuple[dict[str, Stream], dict[str, str]]:
    try:
        doc = json.loads(decode_head(raw, label))
    except (json.JSONDecodeError, RecursionError) as exc:
        raise RecordingError(f"{label}: not valid JSON ({exc.__class__.__name__})") from exc
    if isinstance(doc, dict):
        doc = doc.get("data", doc.get("records", [doc]))
    if not isinstance(doc, list) or not doc:
        raise RecordingError(f"{label}: expected a list of Sensor Logger records")
    groups: dict[str, list[dict[str, Any]]] = {}
    meta: dict[str, str] = {}
    for rec in doc:
        if not isinstance(rec, dict) or "sensor" not in rec:
            continue
        key = _JSON_NAMES.get(str(rec["sensor"]).replace(" ", "").lower())
        if key == "metadata":
            meta.update({str(k).lower(): str(v) for k, v in rec.items()})
        elif key:
            groups.setdefault(key, []).append(rec)
    streams: dict[str, Stream] = {}
    for key, recs in groups.items():
        cols: Stream = {}
        for field in ("time", "seconds_elapsed", "x", "y", "z", "qx", "qy", "qz", "qw"):
            vals = [r.get(field) for r in recs]
            if all(v is None for v in vals):
                continue
            if field == "time":
                try:
                    cols[field] = np.array(
                        [int(str(v).split(".")[0]) for v in vals], dtype=np.int64
                    )
                    continue
                except (TypeError, ValueError, OverflowError):
                    pass
            try:
                cols[field] = np.array([float(v) if v is not None else np.nan for v in vals], float)
            except (TypeError, ValueError) as exc:
                raise RecordingError(f"{label}: {key} field {field!r} is not numeric") from exc
        streams[key] = cols
    if "total" not in streams and "accelerometer" not in streams:
        raise RecordingError(f"{label}: no Accelerometer or TotalAcceleration records")
    return streams, meta


def _bundle_streams(
    bundle: Bundle, notes: list[str] | None = None
) -> tuple[dict[str, Stream], dict[str, str], dict[str, str]]:
    streams: dict[str, Stream] = {}
    labels: dict[str, str] = {}
    meta_raw: dict[str, str] = {}
    for key, names in STREAMS.items():
        name = bundle.find(*names)
        if name is None:
            continue
        labels[key] = bundle.label(name)
        raw = bundle.read(name)
        if key == "metadata":
            meta_raw = _metadata_table(raw, labels[key])
        else:
            streams[key] = _table(raw, labels[key], notes)
    return streams, labels, meta_raw


def read_sensor_logger(path: str | Path) -> Recording:
    """Read a Sensor Logger export: folder, zip, a CSV inside an export folder, or the JSON export."""
    path = Path(path)
    streams: dict[str, Stream] = {}
    labels: dict[str, str] = {}
    meta_raw: dict[str, str] = {}
    notes: list[str] = []
    if path.is_file() and not zipfile.is_zipfile(path) and (
        path.suffix.lower() == ".json" or _starts_like_json(path)
    ):  # the JSON export, also one named .csv
        streams, meta_raw = _json_streams(path.read_bytes(), str(path))
        labels = {k: str(path) for k in streams}
    elif path.is_file() and not zipfile.is_zipfile(path):  # one CSV, whatever its name
        stream_names = {n.lower() for names in STREAMS.values() for n in names}
        parent = Bundle(path.parent)
        if path.name.lower() in stream_names and is_sensor_logger_bundle(parent):
            streams, labels, meta_raw = _bundle_streams(parent, notes)
        else:
            label = str(path)
            streams = {"accelerometer": _table(path.read_bytes(), label, notes)}
            labels = {"accelerometer": label}
    else:
        streams, labels, meta_raw = _bundle_streams(Bundle(path), notes)
    if "total" not in streams and "accelerometer" not in streams:
        raise RecordingError(f"{path}: no Accelerometer.csv or TotalAcceleration.csv in the export")

    platform = meta_raw.get("platform", "").strip().lower() or None
    standardised = _truthy(
        meta_raw.get("standardisation", meta_raw.get("standardization", "false"))
    )
    flip = -1.0 if (platform == "ios" and not standardised) else 1.0

    main_key = "total" if "total" in streams else "accelerometer"
    main = streams[main_key]
    t, origin = _clock(main, labels[main_key], None)
    acc = _xyz(main, labels[main_key]) * flip
    kind = "total" if main_key == "total" else "linear"
    gravity = quat = None
    unused: list[str] = []
    used_t = t[t >= 0]  # the rows the timing checks keep (negative times are pre-start)
    if "gravity" in streams:
        gt, _ = _clock(streams["gravity"], labels["gravity"], origin)
        g = _xyz(streams["gravity"], labels["gravity"]) * flip
        why = stream_coverage_problem(used_t, gt, g)
        if why is None:
            gravity = interpolate_stream(t, gt, g)
        else:
            unused.append(f"{labels['gravity']}: the gravity stream {why}")
    if "orientation" in streams and gravity is None:
        ot, _ = _clock(streams["orientation"], labels["orientation"], origin)
        q = align_quaternions(
            _xyz(streams["orientation"], labels["orientation"], ("qx", "qy", "qz", "qw"))
        )
        why = stream_coverage_problem(used_t, ot, q)
        if why is None:
            quat = interpolate_stream(t, ot, q)
        else:
            unused.append(f"{labels['orientation']}: the orientation stream {why}")
    meta: dict[str, Any] = {
        "format": "sensor-logger",
        "device": meta_raw.get("device name")
        or meta_raw.get("devicename")
        or meta_raw.get("model")
        or None,
        "platform": platform,
        "standardised": standardised,
        "ios_sign_flipped": flip < 0,
        "streams": sorted(streams),
    }
    if notes:
        meta["notes"] = notes
    if "samplerate ms" in meta_raw or "sampleratems" in meta_raw:
        meta["requested_sample_rate_ms"] = meta_raw.get(
            "sampleratems", meta_raw.get("samplerate ms")
        )
    if origin is not None and origin > 9e17:
        import datetime as _dt

        meta["start_time_utc"] = _dt.datetime.fromtimestamp(origin * 1e-9, tz=_dt.UTC).isoformat()
    return build_recording(
        t,
        acc,
        source=str(path),
        kind=kind,
        metadata=meta,
        gravity=gravity,
        quaternion_xyzw=quat,
        units=None,
        drop_negative_times=True,
        reader="sensor-logger",
        unused_streams=unused,
    )
