"""Writers that export a :class:`Recording` in phone-app formats (for end-to-end tests and demos),
and :func:`atomic_write_text`, which every text file pedsense writes goes through.
"""

from __future__ import annotations

import io
import os
import secrets
from pathlib import Path

import numpy as np

from pedsense.recordings.recording import Recording

G = 9.81


def atomic_write_text(path: str | os.PathLike, text: str) -> None:
    """Write ``text`` (UTF-8, newlines as given) to ``path``, atomically: never a half-written file.

    The text goes to a new temporary file beside ``path`` (its folders are made first), which
    then replaces ``path`` in one rename. The temporary name is unique to the call (process id
    and a random token, created exclusively), so threads or processes writing the same path at
    once never share one; the last rename wins. On any failure the temporary file is removed and
    an existing ``path`` is left as it was. Not fsynced: a crash of the machine may lose the
    new file, but never leaves a torn one in its place.

    The file is created with mode 0o666 less the umask, like any other output file
    (:func:`tempfile.mkstemp` would make it private, 0o600).
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    while True:
        tmp = path.with_name(f".{path.name}.{os.getpid()}.{secrets.token_hex(8)}.tmp")
        try:
            fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666)
        except FileExistsError:  # another writer drew the same token: draw again
            continue
        break
    try:
        with os.fdopen(fd, "w", encoding="utf-8", newline="") as fh:
            fh.write(text)
        os.replace(tmp, path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise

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
    atomic_write_text(path, phyphox_with_g_text(rec, tilt_deg))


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
    atomic_write_text(side, json.dumps({**sidecar, "files": [str(p.name) for p in paths]},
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
    atomic_write_text(path, details_text(time_s, columns))
