"""pedsense's own simulation CSV: ``time_s`` plus ``pedestrian_<i>_acceleration_mps2`` columns.

Written by ``pedsense simulate``; a JSON sidecar with the same stem holds the
scenario and the truth. Reading returns one :class:`Recording` per column.
"""

from __future__ import annotations

import json
import os
import re
import tempfile
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from pedsense.errors import RecordingError
from pedsense.recordings.recording import Recording

TIME_COLUMN = "time_s"
COLUMN_PATTERN = re.compile(r"^pedestrian_(\d+)_acceleration_mps2$")


def column_name(index: int) -> str:
    """CSV column of pedestrian ``index`` (0-based in code, 1-based in the file)."""
    return f"pedestrian_{index + 1}_acceleration_mps2"


def sidecar_path(csv_path: str | os.PathLike) -> Path:
    return Path(csv_path).with_suffix(".json")


def _atomic_write_text(path: Path, text: str) -> None:
    """Write via a temporary file in the same folder, then rename: never a half-written file."""
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "w", newline="") as fh:
            fh.write(text)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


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
        _atomic_write_text(sidecar_path(path), json.dumps(sidecar, indent=2) + "\n")
    _atomic_write_text(path, text)


def looks_like_pedsense_csv(first_line: str) -> bool:
    names = [c.strip().strip('"') for c in first_line.strip().split(",")]
    return len(names) >= 2 and names[0] == TIME_COLUMN and all(
        COLUMN_PATTERN.match(n) for n in names[1:]
    )


def read_pedsense_csv(path: str | os.PathLike) -> list[Recording]:
    """Read every pedestrian column of a ``pedsense simulate`` CSV as a :class:`Recording`.

    Metadata from the JSON sidecar (activity, mass, speed, span) is attached when present.
    """
    path = Path(path)
    try:
        with open(path, encoding="utf-8") as fh:
            header = fh.readline()
    except UnicodeDecodeError as exc:
        raise RecordingError(f"{path}: not a text CSV file") from exc
    if not looks_like_pedsense_csv(header):
        raise RecordingError(f"{path}: not a pedsense simulation CSV (header {header.strip()[:60]!r})")
    names = [c.strip().strip('"') for c in header.strip().split(",")]
    try:
        data = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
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
    fs = 1.0 / float(np.median(dt))
    side: dict[str, Any] = {}
    sp = sidecar_path(path)
    if sp.exists():
        try:
            side = json.loads(sp.read_text())
        except json.JSONDecodeError as exc:
            raise RecordingError(f"{sp}: sidecar is not valid JSON ({exc.msg})") from exc
    peds = side.get("pedestrians", [])
    recs = []
    for j, name in enumerate(names[1:]):
        meta: dict[str, Any] = {"format": "pedsense-csv", "column": name,
                                "vertical_method": "simulated (exact vertical)"}
        idx = int(COLUMN_PATTERN.match(name).group(1)) - 1
        if idx < len(peds):
            meta.update(peds[idx])
        if "bridge" in side:
            meta.setdefault("span_m", side["bridge"].get("length_m"))
            if side["bridge"].get("mass_per_length_kgm") is not None:
                meta.setdefault("bridge_mass_per_length_kgm", side["bridge"]["mass_per_length_kgm"])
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
