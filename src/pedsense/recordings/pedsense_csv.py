"""pedsense's own simulation CSV: ``time_s`` plus ``pedestrian_<i>_acceleration_mps2`` columns.

Written by ``pedsense simulate``; a JSON sidecar with the same stem holds the
scenario and the truth. Reading returns one :class:`Recording` per column.
"""

from __future__ import annotations

import io
import json
import math
import os
import re
import warnings
from collections.abc import Sequence
from datetime import datetime
from pathlib import Path
from typing import Any

import numpy as np

from pedsense.errors import RecordingError
from pedsense.recordings.bundle import special_file_kind
from pedsense.recordings.plausibility import MAX_SAMPLE_RATE_HZ, MIN_SAMPLE_RATE_HZ
from pedsense.recordings.recording import ACTIVITIES, Recording
from pedsense.recordings.tabular import Dialect, cut_line_note, unterminated_last_line
from pedsense.recordings.writers import atomic_write_text

TIME_COLUMN = "time_s"
COLUMN_PATTERN = re.compile(r"^pedestrian_(\d+)_acceleration_mps2$")


def column_name(index: int) -> str:
    """CSV column of pedestrian ``index`` (0-based in code, 1-based in the file)."""
    return f"pedestrian_{index + 1}_acceleration_mps2"


def sidecar_path(csv_path: str | os.PathLike) -> Path:
    return Path(csv_path).with_suffix(".json")


def write_pedsense_csv(
    path: str | os.PathLike,
    time_s: np.ndarray,
    accelerations_mps2: Sequence[np.ndarray],
    sidecar: dict[str, Any] | None = None,
) -> None:
    """Write the simulation CSV (and its JSON sidecar when given), atomically."""
    path = Path(path)
    cols = [np.asarray(time_s, float)] + [np.asarray(a, float) for a in accelerations_mps2]
    header = ",".join([TIME_COLUMN] + [column_name(i) for i in range(len(accelerations_mps2))])
    data = np.column_stack(cols)
    lines = [header]
    fmt = ["%.6f"] + ["%.9e"] * len(accelerations_mps2)
    from io import StringIO

    buf = StringIO()
    np.savetxt(buf, data, delimiter=",", fmt=fmt)
    lines.append(buf.getvalue().rstrip("\n"))
    text = "\n".join(lines) + "\n"
    if sidecar is not None:
        atomic_write_text(sidecar_path(path), json.dumps(sidecar, indent=2) + "\n")
    atomic_write_text(path, text)


def looks_like_pedsense_csv(first_line: str) -> bool:
    """True for the header line of a pedsense CSV (a UTF-8 byte-order mark before it is allowed)."""
    names = [c.strip().strip('"') for c in first_line.lstrip("\ufeff").strip().split(",")]
    return len(names) >= 2 and names[0] == TIME_COLUMN and all(
        COLUMN_PATTERN.match(n) for n in names[1:]
    )


#: Sidecar entries (per pedestrian, or under ``bridge``) that must be positive numbers.
_POSITIVE_KEYS = ("pedestrian_mass_kg", "mass_kg", "speed_mps", "span_m",
                  "bridge_mass_per_length_kgm", "pacing_hz", "length_m", "mass_per_length_kgm")
#: ... finite numbers.
_NUMBER_KEYS = ("position_m", "start_time_s")


def _check_value(sp: Path, where: str, key: str, value: Any) -> None:
    def bad(expected: str) -> RecordingError:
        return RecordingError(f"{sp}: sidecar {where}{key} must be {expected}, got {value!r}")

    if value is None:
        return
    if key in _POSITIVE_KEYS or key in _NUMBER_KEYS:
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise bad("a number")
        if not math.isfinite(value) or (key in _POSITIVE_KEYS and value <= 0):
            raise bad("a positive number" if key in _POSITIVE_KEYS else "a finite number")
    elif key == "activity":
        if not isinstance(value, str) or value.strip().lower() not in ACTIVITIES:
            raise bad(f"one of {', '.join(ACTIVITIES)}")
    elif key == "start_time_utc":
        try:
            datetime.fromisoformat(value)
        except (TypeError, ValueError):
            raise bad("an ISO 8601 time") from None


#: A sidecar's stated duration and the record's length may differ by this fraction before a
#: note says so (a cut-off CSV, or the sidecar of another record).
DURATION_MISMATCH = 0.1


def _object(sp: Path, side: dict[str, Any], key: str, where: str = "") -> dict[str, Any]:
    value = side.get(key, {})
    if not isinstance(value, dict):
        raise RecordingError(f"{sp}: sidecar '{where}{key}' must be an object, got {value!r:.40}")
    return value


def stated_duration_s(sp: Path, side: dict[str, Any]) -> float | None:
    """How long the sidecar says the record is (s), or ``None`` when it does not say.

    ``scenario.simulation.duration_s`` when given, else the solver's ``steps`` times its
    ``time_step_s`` (what ``pedsense simulate`` writes). Values of the wrong kind raise a
    one-line :class:`RecordingError` naming the sidecar.
    """
    def positive(where: str, value: Any, whole: bool = False) -> float:
        kind = (int,) if whole else (int, float)
        if isinstance(value, bool) or not isinstance(value, kind) or not (
                math.isfinite(value) and value > 0):
            what = "a positive whole number" if whole else "a positive number"
            raise RecordingError(f"{sp}: sidecar {where} must be {what}, got {value!r:.40}")
        return float(value)

    sim = _object(sp, _object(sp, side, "scenario"), "simulation", "scenario.")
    if sim.get("duration_s") is not None:
        return positive("scenario.simulation.duration_s", sim["duration_s"])
    solver = _object(sp, side, "solver")
    steps, dt = solver.get("steps"), solver.get("time_step_s")
    if steps is None or dt is None:
        return None
    return positive("solver.steps", steps, whole=True) * positive("solver.time_step_s", dt)


def read_sidecar(sp: Path) -> dict[str, Any]:
    """The JSON sidecar of a pedsense CSV (``{}`` when there is none), checked.

    The keys the readers use must have the right shape: an object at the top,
    ``pedestrians`` a list of objects, ``bridge`` an object, and masses, speeds,
    spans, positions, activities and start times valid values. Anything else
    raises a one-line :class:`RecordingError` naming the sidecar.
    """
    if not sp.exists():
        return {}
    if not sp.is_file():
        what = "a folder" if sp.is_dir() else special_file_kind(sp) or "not a regular file"
        raise RecordingError(f"{sp}: the sidecar is {what}, not a JSON file")
    try:
        text = sp.read_text(encoding="utf-8-sig")  # a byte-order mark is allowed
        if not text.strip():
            # what `pedsense identify walk.csv --json > walk.json` leaves: the shell empties
            # the sidecar before identify reads it
            raise RecordingError(f"{sp}: the sidecar is empty (overwritten, e.g. by "
                                 f"'--json > {sp.name}'?); move it away to read the CSV alone")
        side = json.loads(text)
    except UnicodeDecodeError as exc:
        raise RecordingError(f"{sp}: sidecar is not UTF-8 text") from exc
    except json.JSONDecodeError as exc:
        raise RecordingError(f"{sp}: sidecar is not valid JSON ({exc.msg})") from exc
    except RecursionError as exc:
        raise RecordingError(f"{sp}: sidecar JSON is nested too deeply") from exc
    if not isinstance(side, dict):
        raise RecordingError(f"{sp}: sidecar must be a JSON object, got a {type(side).__name__}")
    if "bridge_frequencies_hz" in side and "peaks" in side:
        raise RecordingError(f"{sp}: holds an identification (pedsense identify --json), not "
                             "the simulation's sidecar; move it away to read the CSV alone")
    peds = side.get("pedestrians", [])
    if not isinstance(peds, list):
        raise RecordingError(f"{sp}: sidecar 'pedestrians' must be a list, got {peds!r:.40}")
    for i, ped in enumerate(peds):
        if not isinstance(ped, dict):
            raise RecordingError(
                f"{sp}: sidecar pedestrians[{i}] must be an object, got {ped!r:.40}"
            )
        for key, value in ped.items():
            _check_value(sp, f"pedestrians[{i}].", key, value)
    bridge = side.get("bridge", {})
    if not isinstance(bridge, dict):
        raise RecordingError(f"{sp}: sidecar 'bridge' must be an object, got {bridge!r:.40}")
    for key in ("length_m", "mass_per_length_kgm"):
        _check_value(sp, "bridge.", key, bridge.get(key))
    stated_duration_s(sp, side)
    return side


#: Relative slack on the sample-rate limits: ``time_s`` is written with 6 decimals.
_RATE_SLACK = 1e-6


def check_sample_rate(fs: float, step_s: float, path: Path) -> None:
    """Refuse a pedsense CSV whose ``time_s`` steps give no phone rate: outside
    :data:`~pedsense.recordings.plausibility.MIN_SAMPLE_RATE_HZ` to
    :data:`~pedsense.recordings.plausibility.MAX_SAMPLE_RATE_HZ` (the range generic CSVs use),
    usually a time column in ns or ms instead of s."""
    lo, hi = MIN_SAMPLE_RATE_HZ, MAX_SAMPLE_RATE_HZ
    if lo * (1 - _RATE_SLACK) <= fs <= hi * (1 + _RATE_SLACK):
        return
    raise RecordingError(
        f"{path}: time_s steps by {step_s:.4g} s (median), a sample rate of {fs:.4g} Hz; a "
        f"recording must be sampled at {lo:g} Hz to {hi / 1000:g} kHz, with time_s in seconds"
    )


def read_pedsense_csv(path: str | os.PathLike) -> list[Recording]:
    """Read every pedestrian column of a ``pedsense simulate`` CSV as a :class:`Recording`.

    Metadata from the JSON sidecar (activity, mass, speed, span) is attached when present.
    ``metadata["notes"]`` says what the reader found doubtful: a last line without a line
    ending (dropped: it may have been cut off mid-number), or a sidecar that states a
    duration far from the record's length.
    """
    path = Path(path)
    try:
        with open(path, encoding="utf-8-sig") as fh:  # a byte-order mark is no part of the header
            header = fh.readline()
    except UnicodeDecodeError as exc:
        raise RecordingError(f"{path}: not a text CSV file") from exc
    if not looks_like_pedsense_csv(header):
        raise RecordingError(f"{path}: not a pedsense simulation CSV (header {header.strip()[:60]!r})")
    names = [c.strip().strip('"') for c in header.strip().split(",")]
    notes: list[str] = []
    source: Any = path
    cut = unterminated_last_line(path, Dialect(",", ".", tuple(names), 1), str(path))
    if cut is not None:
        notes.append(cut_line_note(cut, str(path)))
        with open(path, "rb") as fh:
            source = io.StringIO(fh.read(cut.offset).decode("utf-8", errors="replace"))
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", UserWarning)  # "input contained no data": said below
            data = np.loadtxt(source, delimiter=",", skiprows=1, ndmin=2)
    except ValueError as exc:
        raise RecordingError(f"{path}: malformed numbers ({exc})") from exc
    if data.shape[0] < 2:
        raise RecordingError(f"{path}: needs at least 2 data rows, found {data.shape[0]}")
    if data.shape[1] != len(names):
        raise RecordingError(f"{path}: {data.shape[1]} columns but header names {len(names)}")
    t = data[:, 0]
    dt = np.diff(t)
    if np.any(~np.isfinite(t)) or np.any(dt <= 0):
        raise RecordingError(f"{path}: time_s is not strictly increasing")
    step = float(np.median(dt))
    fs = 1.0 / step
    check_sample_rate(fs, step, path)
    sp = sidecar_path(path)
    side = read_sidecar(sp)
    stated = stated_duration_s(sp, side)
    held = float(t[-1] - t[0]) + 1.0 / fs
    if stated is not None and abs(held - stated) > DURATION_MISMATCH * stated:
        notes.append(f"the sidecar {sp.name} says the record lasts {stated:.4g} s, but "
                     f"{path.name} holds {held:.4g} s: the CSV may have been cut short, or the "
                     "sidecar belongs to another record")
    peds = side.get("pedestrians", [])
    bridge = side.get("bridge", {})
    recs = []
    for j, name in enumerate(names[1:]):
        idx = int(COLUMN_PATTERN.match(name).group(1)) - 1
        meta: dict[str, Any] = dict(peds[idx]) if idx < len(peds) else {}
        if bridge.get("length_m") is not None:
            meta.setdefault("span_m", bridge["length_m"])
        if bridge.get("mass_per_length_kgm") is not None:
            meta.setdefault("bridge_mass_per_length_kgm", bridge["mass_per_length_kgm"])
        # what the reader knows wins over the sidecar
        meta.update({"format": "pedsense-csv", "column": name,
                     "vertical_method": "simulated (exact vertical)"})
        if notes:
            meta["notes"] = list(notes)
        else:
            meta.pop("notes", None)
        recs.append(
            Recording(
                time_s=t,
                acceleration_mps2=data[:, j + 1],
                sample_rate_hz=fs,
                metadata=meta,
                provenance={"source": str(path), "reader": "pedsense-csv"},
            )
        )
    return recs


def is_simulation_sidecar(doc: Any) -> bool:
    """Whether a parsed JSON document is what ``pedsense simulate`` writes beside its CSVs (an
    object with ``scenario`` and ``truth``), not a Sensor Logger export (``data``, ``records``
    or ``sensor`` records)."""
    return (isinstance(doc, dict) and "scenario" in doc and "truth" in doc
            and not ({"data", "records", "sensor"} & set(doc)))

