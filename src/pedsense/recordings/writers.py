"""Writers that export a :class:`Recording` in phone-app formats (for end-to-end tests and demos)."""

from __future__ import annotations

import io
import os
from pathlib import Path

import numpy as np

from pedsense.recordings.pedsense_csv import _atomic_write_text
from pedsense.recordings.recording import Recording

G = 9.81

PHYPHOX_WITH_G_HEADER = (
    '"Time (s)","Acceleration x (m/s^2)","Acceleration y (m/s^2)",'
    '"Acceleration z (m/s^2)","Absolute acceleration (m/s^2)"'
)


def phyphox_with_g_text(rec: Recording, tilt_deg: float = 0.0) -> str:
    """A phyphox "Acceleration with g" CSV of ``rec``.

    The phone is held still relative to the body, tilted by ``tilt_deg`` about
    its x axis (0 = lying flat, screen up), so gravity and the vertical signal
    split between the y and z axes as they would on a real phone.
    """
    th = np.deg2rad(tilt_deg)
    up = rec.acceleration_mps2 + G  # accelerometers read +g upward at rest
    ax = np.zeros_like(up)
    ay = up * np.sin(th)
    az = up * np.cos(th)
    absolute = np.sqrt(ax**2 + ay**2 + az**2)
    buf = io.StringIO()
    t = rec.time_s - rec.time_s[0]
    np.savetxt(buf, np.column_stack([t, ax, ay, az, absolute]), delimiter=",", fmt="%.9E")
    return PHYPHOX_WITH_G_HEADER + "\n" + buf.getvalue()


def write_phyphox_csv(path: str | os.PathLike, rec: Recording, tilt_deg: float = 0.0) -> None:
    """Write ``rec`` as a phyphox "Acceleration with g" CSV, atomically."""
    _atomic_write_text(Path(path), phyphox_with_g_text(rec, tilt_deg))


def export_simulation(
    out: str | os.PathLike,
    recordings: list[Recording],
    sidecar: dict,
    fmt: str = "pedsense",
    tilt_deg: float = 0.0,
) -> list[Path]:
    """Write simulated phone records; returns the paths written.

    ``pedsense``: one CSV, ``time_s`` + ``pedestrian_<i>_acceleration_mps2``, and
    ``<out>.json``. ``phyphox``: one "Acceleration with g" CSV per pedestrian
    (``out`` itself for a single pedestrian, else ``<stem>_pedestrian_<i>.csv``)
    and the same JSON sidecar.
    """
    import json

    from pedsense.recordings.pedsense_csv import sidecar_path, write_pedsense_csv

    out = Path(out)
    if fmt == "pedsense":
        t = recordings[0].time_s if recordings else np.zeros(0)
        write_pedsense_csv(out, t, [r.acceleration_mps2 for r in recordings], sidecar)
        return [out, sidecar_path(out)]
    if fmt != "phyphox":
        raise ValueError(f"unknown export format {fmt!r}")
    paths = (
        [out]
        if len(recordings) == 1
        else [out.with_name(f"{out.stem}_pedestrian_{i + 1}{out.suffix or '.csv'}")
              for i in range(len(recordings))]
    )
    for p, r in zip(paths, recordings, strict=True):
        write_phyphox_csv(p, r, tilt_deg)
    side = sidecar_path(out)
    _atomic_write_text(side, json.dumps({**sidecar, "files": [str(p.name) for p in paths]},
                                        indent=2) + "\n")
    return [*paths, side]


def details_text(
    time_s: np.ndarray, columns: dict[str, np.ndarray]
) -> str:
    """A CSV with ``time_s`` and the named columns (NaN written as empty)."""
    names = ["time_s", *columns]
    data = np.column_stack([time_s, *columns.values()])
    buf = io.StringIO()
    np.savetxt(buf, data, delimiter=",", fmt="%.9e")
    return ",".join(names) + "\n" + buf.getvalue().replace("nan", "")


def write_details_csv(path: str | os.PathLike, time_s: np.ndarray,
                      columns: dict[str, np.ndarray]) -> None:
    """Write positions, contact forces and bridge responses of a simulation, atomically."""
    _atomic_write_text(Path(path), details_text(time_s, columns))
