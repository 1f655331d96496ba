"""Generators of phone-app files for the recording tests (written into tmp_path by the tests).

The synthetic walker: a phone held at a fixed or slowly changing tilt, feeling
gravity plus a vertical walking acceleration at a known pacing rate. Each
writer mirrors what the app really writes (GUIDE §7).
"""

from __future__ import annotations

import json
import zipfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np

G = 9.80665


@dataclass
class Walk:
    """Ground truth of a synthetic walk, in the device frame (Android sign)."""

    time_s: np.ndarray
    vertical_mps2: np.ndarray  # upward, gravity removed: the truth readers must recover
    total_mps2: np.ndarray  # specific force incl. gravity, device frame
    gravity_mps2: np.ndarray  # gravity reaction (points up), device frame
    quat_xyzw: np.ndarray  # rotation device -> world (east, north, up)
    pacing_hz: float

    @property
    def linear_mps2(self) -> np.ndarray:
        return self.total_mps2 - self.gravity_mps2


def _rotation(roll: np.ndarray, pitch: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Rotation matrices device->world and quaternions (x, y, z, w) for roll about x then pitch about y."""
    cr, sr = np.cos(roll / 2), np.sin(roll / 2)
    cp, sp = np.cos(pitch / 2), np.sin(pitch / 2)
    # q = q_pitch(y) * q_roll(x)
    w = cp * cr
    x = cp * sr
    y = sp * cr
    z = -sp * sr
    q = np.column_stack([x, y, z, w])
    xx, yy, zz, ww = x, y, z, w
    r = np.empty((roll.size, 3, 3))
    r[:, 0, 0] = 1 - 2 * (yy**2 + zz**2)
    r[:, 0, 1] = 2 * (xx * yy - zz * ww)
    r[:, 0, 2] = 2 * (xx * zz + yy * ww)
    r[:, 1, 0] = 2 * (xx * yy + zz * ww)
    r[:, 1, 1] = 1 - 2 * (xx**2 + zz**2)
    r[:, 1, 2] = 2 * (yy * zz - xx * ww)
    r[:, 2, 0] = 2 * (xx * zz - yy * ww)
    r[:, 2, 1] = 2 * (yy * zz + xx * ww)
    r[:, 2, 2] = 1 - 2 * (xx**2 + yy**2)
    return r, q


def walk(
    duration_s: float = 20.0,
    rate_hz: float = 100.0,
    pacing_hz: float = 1.8,
    roll_rad: float = 0.5,
    pitch_rad: float = -0.3,
    sway_rad: float = 0.0,
    seed: int = 0,
) -> Walk:
    """A synthetic walk; ``sway_rad`` rocks the phone at the pacing rate (makes low-pass biased)."""
    rng = np.random.default_rng(seed)
    t = np.arange(int(round(duration_s * rate_hz))) / rate_hz
    a_up = (
        2.0 * np.sin(2 * np.pi * pacing_hz * t)
        + 0.6 * np.sin(2 * np.pi * 2 * pacing_hz * t + 0.4)
        + 0.05 * rng.standard_normal(t.size)
    )
    a_h = 1.0 * np.sin(2 * np.pi * pacing_hz / 2 * t)  # lateral sway, horizontal
    roll = roll_rad + sway_rad * np.sin(2 * np.pi * pacing_hz * t)
    pitch = pitch_rad + 0.0 * t
    r, q = _rotation(roll, pitch)
    f_world = np.column_stack([a_h, np.zeros_like(t), G + a_up])
    g_world = np.column_stack([np.zeros_like(t), np.zeros_like(t), np.full_like(t, G)])
    rt = np.transpose(r, (0, 2, 1))
    total = np.einsum("nij,nj->ni", rt, f_world)
    grav = np.einsum("nij,nj->ni", rt, g_world)
    return Walk(t, a_up, total, grav, q, pacing_hz)


def fmt_numbers(values: np.ndarray, decimal: str = ".", fmt: str = "%.9E") -> list[str]:
    out = [fmt % v for v in values]
    return [s.replace(".", decimal) for s in out] if decimal != "." else out


def phyphox_table(
    t: np.ndarray,
    xyz: np.ndarray,
    sep: str = ",",
    decimal: str = ".",
    kind: str = "with g",
    unit: str = "m/s^2",
) -> str:
    """A phyphox CSV body: quoted headers, ``5.834833311E-3``-style numbers."""
    if kind == "with g":
        names = [f"Acceleration {a} ({unit})" for a in "xyz"] + [f"Absolute acceleration ({unit})"]
    elif kind == "linear":
        names = [f"Linear Acceleration {a} ({unit})" for a in "xyz"] + [
            f"Absolute acceleration ({unit})"
        ]
    elif kind == "multi":
        names = [f"{a.upper()} ({unit})" for a in "xyz"]
    else:
        raise ValueError(kind)
    header = sep.join(f'"{n}"' for n in ["Time (s)", *names])
    cols = [t, xyz[:, 0], xyz[:, 1], xyz[:, 2]]
    if kind != "multi":
        cols.append(np.linalg.norm(xyz, axis=1))
    strs = [fmt_numbers(c, decimal) for c in cols]
    lines = [header] + [sep.join(row) for row in zip(*strs, strict=True)]
    return "\n".join(lines) + "\n"


def phyphox_zip(
    path: Path,
    w: Walk,
    pauses: list[tuple[float, float]] = (),
    sep: str = ",",
    decimal: str = ".",
    start_epoch_s: float = 1_700_000_000.0,
    kind: str = "with g",
    data_name: str = "Raw Data.csv",
) -> Path:
    """A phyphox zip export. ``pauses``: (experiment time, pause length s) pairs.

    phyphox's experiment time stands still during a pause, so the data's time
    column is continuous; only meta/time.csv shows the pause.
    """
    xyz = w.total_mps2 if kind == "with g" else w.linear_mps2
    data = phyphox_table(w.time_s, xyz, sep, decimal, kind)
    q = '"'
    ev = [f"{q}event{q}", f"{q}experiment time{q}", f"{q}system time{q}", f"{q}system time text{q}"]
    rows = [sep.join(ev)]
    sys_off = 0.0

    def row(name: str, e: float, s: float) -> str:
        e_s, s_s = fmt_numbers(np.array([e, s]), decimal, "%.9E")
        return sep.join([f'"{name}"', e_s, s_s, '"2023-11-14 22:13:20.000 UTC+00:00"'])

    rows.append(row("START", 0.0, start_epoch_s))
    for e, dur in pauses:
        rows.append(row("PAUSE", e, start_epoch_s + e + sys_off))
        sys_off += dur
        rows.append(row("START", e, start_epoch_s + e + sys_off))
    rows.append(row("PAUSE", float(w.time_s[-1]), start_epoch_s + float(w.time_s[-1]) + sys_off))
    device = (
        sep.join(['"property"', '"value"'])
        + "\n"
        + "\n".join(
            sep.join([f'"{k}"', f'"{v}"'])
            for k, v in [
                ("version", "1.1.11"),
                ("deviceModel", "Pixel 6"),
                ("deviceBrand", "google"),
                ("deviceManufacturer", "Google"),
                ("accelerometer Name", "LSM6DSR"),
            ]
        )
    )
    with zipfile.ZipFile(path, "w") as zf:
        zf.writestr(data_name, data)
        zf.writestr("meta/device.csv", device + "\n")
        zf.writestr("meta/time.csv", "\n".join(rows) + "\n")
    return path


def sensor_logger_files(
    w: Walk,
    platform: str = "android",
    standardised: bool | None = None,
    streams: tuple[str, ...] = ("TotalAcceleration", "Accelerometer", "Gravity", "Orientation"),
    start_ns: int = 1_698_000_000_000_000_000,
    negative_rows: int = 3,
    gravity_rate_divisor: int = 2,
) -> dict[str, str]:
    """The CSV files of a Sensor Logger export (name -> text).

    iOS without standardisation writes every axis with the opposite sign.
    Gravity is written at a lower rate (a fused stream), and the first
    ``negative_rows`` accelerometer rows have negative ``seconds_elapsed``.
    """
    flip = -1.0 if (platform == "ios" and not standardised) else 1.0
    out: dict[str, str] = {}
    t = w.time_s.copy()
    if negative_rows:
        t = t - t[negative_rows]  # first rows before the recording start

    def axis_csv(tt: np.ndarray, xyz: np.ndarray) -> str:
        ns = start_ns + np.round(tt * 1e9).astype(np.int64)
        lines = ["time,seconds_elapsed,z,y,x"]
        lines += [
            f"{n},{s:.9f},{z:.9g},{y:.9g},{x:.9g}"
            for n, s, (x, y, z) in zip(ns, tt, xyz, strict=True)
        ]
        return "\n".join(lines) + "\n"

    if "TotalAcceleration" in streams:
        out["TotalAcceleration.csv"] = axis_csv(t, w.total_mps2 * flip)
    if "Accelerometer" in streams:
        out["Accelerometer.csv"] = axis_csv(t, w.linear_mps2 * flip)
    k = gravity_rate_divisor
    if "Gravity" in streams:
        out["Gravity.csv"] = axis_csv(t[::k], w.gravity_mps2[::k] * flip)
    if "Orientation" in streams:
        ns = start_ns + np.round(t[::k] * 1e9).astype(np.int64)
        lines = ["time,seconds_elapsed,qz,qy,qx,qw,roll,pitch,yaw"]
        for n, s, (x, y, z, qw) in zip(ns, t[::k], w.quat_xyzw[::k], strict=True):
            lines.append(f"{n},{s:.9f},{z:.9g},{y:.9g},{x:.9g},{qw:.9g},0,0,0")
        out["Orientation.csv"] = "\n".join(lines) + "\n"
    meta_cols = [
        "version",
        "device name",
        "recording epoch time",
        "recording time",
        "platform",
        "appVersion",
        "sampleRateMs",
    ]
    meta_vals = [
        "3",
        "Test Phone",
        str(start_ns // 1_000_000),
        "2023-10-22_18-40-00",
        platform,
        "1.30.0",
        "10",
    ]
    if standardised is not None:
        meta_cols.append("standardisation")
        meta_vals.append("true" if standardised else "false")
    out["Metadata.csv"] = ",".join(meta_cols) + "\n" + ",".join(meta_vals) + "\n"
    return out


def write_folder(path: Path, files: dict[str, str]) -> Path:
    path.mkdir(parents=True, exist_ok=True)
    for name, text in files.items():
        (path / name).write_text(text)
    return path


def write_zip(path: Path, files: dict[str, str], prefix: str = "") -> Path:
    with zipfile.ZipFile(path, "w") as zf:
        for name, text in files.items():
            zf.writestr(prefix + name, text)
    return path


def sensor_logger_json(
    w: Walk, platform: str = "android", start_ns: int = 1_698_000_000_000_000_000
) -> str:
    """Sensor Logger's JSON export: one record per sample, numbers as strings."""
    recs: list[dict[str, str]] = []
    for name, xyz in (("TotalAcceleration", w.total_mps2), ("Gravity", w.gravity_mps2)):
        for tt, (x, y, z) in zip(w.time_s, xyz, strict=True):
            recs.append(
                {
                    "sensor": name,
                    "time": str(start_ns + int(round(tt * 1e9))),
                    "seconds_elapsed": f"{tt:.9f}",
                    "z": f"{z:.9g}",
                    "y": f"{y:.9g}",
                    "x": f"{x:.9g}",
                }
            )
    recs.append({"sensor": "Metadata", "platform": platform, "device name": "JSON Phone"})
    return json.dumps(recs)


def generic_csv(
    w: Walk,
    time_unit: str = "s",
    header: bool = True,
    accel_unit: str = "m/s^2",
    vertical_only: bool = False,
    epoch_ns: int = 1_600_000_000_000_000_000,
) -> str:
    """A generic CSV: time in s/ms/ns or ISO, three axes (or one vertical), m/s^2 or g."""
    scale = {"s": 1.0, "ms": 1e3, "ns": 1e9}
    if vertical_only:
        data = (w.vertical_mps2 + G)[:, None]
        names = ["acc_vertical"]
    else:
        data = w.total_mps2
        names = ["ax", "ay", "az"]
    if accel_unit == "g":
        data = data / G
    unit_tag = "g" if accel_unit == "g" else "m/s^2"
    if time_unit == "iso":
        import pandas as pd

        stamps = pd.to_datetime(epoch_ns + np.round(w.time_s * 1e9).astype(np.int64), utc=True)
        tcol = [s.strftime("%Y-%m-%dT%H:%M:%S.%fZ") for s in stamps]
        tname = "timestamp"
    elif time_unit == "ns":
        tcol = [str(v) for v in (epoch_ns + np.round(w.time_s * 1e9).astype(np.int64))]
        tname = "time (ns)"
    else:
        tcol = [f"{v * scale[time_unit]:.6f}" for v in w.time_s]
        tname = f"time ({time_unit})"
    lines = []
    if header:
        lines.append(",".join([tname] + [f"{n} ({unit_tag})" for n in names]))
    for i, tc in enumerate(tcol):
        lines.append(",".join([tc] + [f"{v:.7g}" for v in data[i]]))
    return "\n".join(lines) + "\n"


#: The start of an AppleDouble file (``._name``), what macOS writes beside a file with
#: extended attributes, e.g. into ``__MACOSX/`` of a zip made by Finder's "Compress".
APPLEDOUBLE = b"\x00\x05\x16\x07\x00\x02\x00\x00Mac OS X        " + bytes(64)


def zip_folder(folder: Path, z: Path, style: str = "zip", top: str | None = None) -> Path:
    """``folder`` zipped with its own name as top-level folder (``top`` instead, if given),
    as a tool does it: ``"zip"`` (``zip -r z folder/``: folder entries too), ``"finder"``
    (macOS "Compress": folder entries, a ``.DS_Store`` and ``__MACOSX/`` with a ``._*``
    AppleDouble file per file), ``"windows"`` ("Send to > Compressed folder": files only)
    or ``"backslash"`` (PowerShell 5's Compress-Archive: ``\\`` between the names)."""
    top = folder.name if top is None else top
    files = sorted(p for p in folder.rglob("*") if p.is_file())
    dirs = sorted(p for p in folder.rglob("*") if p.is_dir())
    with zipfile.ZipFile(z, "w", zipfile.ZIP_DEFLATED) as zf:
        if style in ("zip", "finder"):
            zf.writestr(f"{top}/", b"")
            for d in dirs:
                zf.writestr(f"{top}/{d.relative_to(folder).as_posix()}/", b"")
        for f in files:
            name = f"{top}/{f.relative_to(folder).as_posix()}"
            zf.writestr(name.replace("/", "\\") if style == "backslash" else name, f.read_bytes())
        if style == "finder":
            zf.writestr(f"{top}/.DS_Store", b"\x00\x00\x00\x01Bud1" + bytes(32))
            zf.writestr("__MACOSX/", b"")
            zf.writestr(f"__MACOSX/{top}/", b"")
            for f in files:
                rel = f.relative_to(folder)
                parent = "" if rel.parent == Path(".") else f"{rel.parent.as_posix()}/"
                zf.writestr(f"__MACOSX/{top}/{parent}._{f.name}", APPLEDOUBLE)
            zf.writestr(f"__MACOSX/{top}/._.DS_Store", APPLEDOUBLE)
    return z


def phyphox_folder(path: Path, w: Walk, start_epoch_s: float = 1_700_000_000.0) -> Path:
    """A phyphox export unzipped: ``Raw Data.csv``, ``meta/device.csv``, ``meta/time.csv``."""
    path.mkdir(parents=True, exist_ok=True)
    with zipfile.ZipFile(phyphox_zip(path / "export.zip", w, start_epoch_s=start_epoch_s)) as zf:
        zf.extractall(path)
    (path / "export.zip").unlink()
    return path


def phyphox_workbook(path: Path, w: Walk, time_rows: list[list], *, absolute: bool = False,
                     device: list[list[str]] | None = None) -> Path:
    """A phyphox xlsx export of ``w``: a "Raw Data" sheet (with an absolute-acceleration
    column if ``absolute``), "Metadata Device" rows if given, and "Metadata Time" rows."""
    import openpyxl

    wb = openpyxl.Workbook()
    ws = wb.active
    ws.title = "Raw Data"
    ws.append(["Time (s)"] + [f"Acceleration {a} (m/s^2)" for a in "xyz"]
              + (["Absolute acceleration (m/s^2)"] if absolute else []))
    for t, (x, y, z) in zip(w.time_s, w.total_mps2, strict=True):
        ws.append([float(t), float(x), float(y), float(z)]
                  + ([float(np.sqrt(x * x + y * y + z * z))] if absolute else []))
    if device is not None:
        md = wb.create_sheet("Metadata Device")
        md.append(["property", "value"])
        for row in device:
            md.append(row)
    mt = wb.create_sheet("Metadata Time")
    mt.append(["event", "experiment time", "system time", "system time text"])
    for row in time_rows:
        mt.append(row)
    wb.save(path)
    return path
