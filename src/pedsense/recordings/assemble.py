"""From parsed phone streams to one :class:`Recording`: timing checks, units, vertical.

Every phone reader ends here, so all formats get the same timing checks
(:mod:`pedsense.recordings.timing`) and the same vertical extraction
(:mod:`pedsense.recordings.vertical`), and record what was done the same way.
"""

from __future__ import annotations

import hashlib
import os
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any, Literal

import numpy as np

from pedsense.errors import RecordingError
from pedsense.recordings import vertical as vert
from pedsense.recordings.plausibility import check_acceleration_scale, saturation_note
from pedsense.recordings.recording import Recording
from pedsense.recordings.timing import regularise

Kind = Literal["total", "linear", "vertical"]


def interpolate_stream(
    target_time_s: np.ndarray, time_s: np.ndarray, values: np.ndarray
) -> np.ndarray:
    """Values of another stream (its own clock and rate) at ``target_time_s``, per column.

    Used to bring a gravity or orientation stream onto the accelerometer's
    clock; the stream is sorted and de-duplicated first. Outside its time span
    the end values are held, so readers ask :func:`stream_coverage_problem` first.
    """
    t = np.asarray(time_s, float)
    v = np.asarray(values, float)
    if v.ndim == 1:
        v = v[:, None]
    ok = np.isfinite(t) & np.all(np.isfinite(v), axis=1)
    t, v = t[ok], v[ok]
    order = np.argsort(t, kind="stable")
    t, v = t[order], v[order]
    keep = np.concatenate(([True], np.diff(t) > 0)) if t.size else np.zeros(0, bool)
    t, v = t[keep], v[keep]
    if t.size == 0:
        return np.full((np.size(target_time_s), v.shape[1]), np.nan)
    return np.column_stack([np.interp(target_time_s, t, v[:, j]) for j in range(v.shape[1])])


#: An auxiliary stream (gravity, orientation) stands for the accelerometer's vertical only when
#: every accelerometer sample has one of the stream's samples within this many seconds: it must
#: cover the accelerometer's span to within this at each end, with no longer hole inside.
AUX_MAX_DISTANCE_S = 1.0
#: ... and when it is sampled at least this fast (median step) where it overlaps the
#: accelerometer: a slower stream cannot follow a phone that rocks at the pacing rate (about
#: 2 Hz), so it is no better than the low-pass estimate.
AUX_MIN_RATE_HZ = 5.0


def stream_coverage_problem(
    target_time_s: np.ndarray, time_s: np.ndarray, values: np.ndarray
) -> str | None:
    """Why a gravity or orientation stream cannot give the vertical at ``target_time_s`` (the
    accelerometer's sample times), as a phrase, or ``None`` when it can.

    Only the stream's rows with a finite time and finite values count. It must have a sample
    within :data:`AUX_MAX_DISTANCE_S` of every (finite) accelerometer time, and a median step
    over the overlap of at most ``1 / AUX_MIN_RATE_HZ``. Without this check
    :func:`interpolate_stream` would hold a stream's end values over the rest of the record
    (two rows of gravity standing for 20 s, a vertical labelled exact).
    """
    tt = np.asarray(target_time_s, float).ravel()
    tt = tt[np.isfinite(tt)]
    if tt.size == 0:
        return None  # no accelerometer times: the timing checks refuse the file
    t = np.asarray(time_s, float).ravel()
    v = np.asarray(values, float)
    if v.ndim == 1:
        v = v[:, None]
    ok = np.isfinite(t) & np.all(np.isfinite(v), axis=1)
    ts = np.unique(t[ok])
    a0, a1 = float(tt.min()), float(tt.max())
    if ts.size < 2:
        return (f"has {ts.size} usable sample(s) (a finite time and values) for the "
                f"accelerometer's {a1 - a0:.3g} s")
    i = np.clip(np.searchsorted(ts, tt), 1, ts.size - 1)
    dist = np.minimum(np.abs(tt - ts[i - 1]), np.abs(ts[i] - tt))
    far = dist > AUX_MAX_DISTANCE_S
    if far.any():
        return (f"({ts.size} samples, {ts[0]:.3g} to {ts[-1]:.3g} s) does not cover the "
                f"accelerometer's {a0:.3g} to {a1:.3g} s: {far.mean():.0%} of the accelerometer "
                f"samples have none of its samples within {AUX_MAX_DISTANCE_S:g} s")
    inside = ts[(ts >= a0 - AUX_MAX_DISTANCE_S) & (ts <= a1 + AUX_MAX_DISTANCE_S)]
    step = float(np.median(np.diff(inside))) if inside.size >= 2 else np.inf
    if not step * AUX_MIN_RATE_HZ <= 1.0:
        return (f"is sampled at only {1.0 / step:.3g} Hz, too slow to follow the phone's motion "
                f"(it needs {AUX_MIN_RATE_HZ:g} Hz or more)")
    return None


def align_quaternions(q_xyzw: np.ndarray) -> np.ndarray:
    """Flip signs so consecutive quaternions agree (q and -q are one rotation), then interpolation is safe."""
    q = np.asarray(q_xyzw, float).copy()
    if q.shape[0] < 2:
        return q
    dots = np.einsum("ij,ij->i", q[1:], q[:-1])
    flips = np.concatenate(([1.0], np.cumprod(np.where(dots < 0, -1.0, 1.0))))
    return q * flips[:, None]


def file_digest(path: Path) -> str:
    """SHA-256 of a file, or of a folder's files (names and contents, sorted)."""
    h = hashlib.sha256()
    if path.is_dir():
        for p in sorted(q for q in path.rglob("*") if q.is_file()):
            h.update(str(p.relative_to(path)).encode())
            h.update(file_digest(p).encode())
        return h.hexdigest()
    with open(path, "rb") as fh:
        for block in iter(lambda: fh.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def _checked_gravity(g: np.ndarray, src: str) -> np.ndarray:
    """The gravity stream in m/s^2; refused when it cannot be the direction of gravity."""
    if vert.looks_like_g_units(g):
        g = g * vert.STANDARD_GRAVITY_MPS2
    med = vert.median_norm(g)
    if not 0.5 * vert.STANDARD_GRAVITY_MPS2 < med < 1.5 * vert.STANDARD_GRAVITY_MPS2:
        raise RecordingError(
            f"{src}: the gravity stream has a median magnitude of {med:.3g} m/s^2, not about "
            "9.81 (all zeros or wrong units): it cannot give the vertical"
        )
    n_zero = int(np.sum(np.linalg.norm(g, axis=1) < 0.1 * vert.STANDARD_GRAVITY_MPS2))
    if n_zero:
        raise RecordingError(
            f"{src}: the gravity stream has {n_zero} zero (or near-zero) vector(s): "
            "it cannot give the vertical there"
        )
    return g


def _check_quaternions(q: np.ndarray, src: str) -> None:
    """Refuse zero (or near-zero) orientation quaternions: they describe no rotation."""
    n_zero = int(np.sum(np.linalg.norm(q, axis=1) < 0.5))
    if n_zero:
        raise RecordingError(
            f"{src}: the orientation stream has {n_zero} zero (or near-zero) quaternion(s); "
            "a rotation quaternion has length 1"
        )


def _segments(t: np.ndarray, fs: float) -> list[slice]:
    cuts = np.flatnonzero(np.diff(t) > 2.0 / fs)
    b = np.concatenate(([0], cuts + 1, [t.size]))
    return [slice(int(lo), int(hi)) for lo, hi in zip(b[:-1], b[1:], strict=True)]


def build_recording(
    time_s: np.ndarray,
    acceleration: np.ndarray,
    *,
    source: str | os.PathLike,
    kind: Kind,
    metadata: Mapping[str, Any],
    gravity: np.ndarray | None = None,
    quaternion_xyzw: np.ndarray | None = None,
    units: Literal["mps2", "g"] | None = None,
    drop_negative_times: bool = True,
    reader: str = "",
    digest: bool = True,
    unused_streams: Sequence[str] = (),
) -> Recording:
    """Clean the clock, fix units, extract the vertical, and wrap it all in a :class:`Recording`.

    Parameters
    ----------
    time_s
        Sample times (s) of ``acceleration``; any origin, seconds resolution.
    acceleration
        ``(n, 3)`` device-frame axes (Android sign) or ``(n,)`` vertical.
    kind
        ``"total"`` (gravity included), ``"linear"`` (gravity removed) or
        ``"vertical"`` (one column). A ``"linear"`` stream that turns out to
        carry gravity is treated as ``"total"``.
    gravity, quaternion_xyzw
        Auxiliary streams already interpolated onto ``time_s`` (or ``None``).
    units
        ``"g"`` or ``"mps2"``; ``None`` guesses from the magnitude (a median
        norm near 1 means g).
    unused_streams
        Why an auxiliary stream the file holds was not used (e.g. from
        :func:`stream_coverage_problem`), one phrase naming the file each: each
        becomes a ``metadata["notes"]`` entry that also says which method gave the
        vertical instead.
    """
    src = str(source)
    acc = np.asarray(acceleration, float)
    if acc.ndim == 1:
        acc = acc[:, None]
    n_acc = acc.shape[1]
    cols = [acc]
    if gravity is not None:
        cols.append(np.asarray(gravity, float))
    if quaternion_xyzw is not None:
        cols.append(np.asarray(quaternion_xyzw, float))
    reg = regularise(
        time_s,
        np.column_stack(cols),
        src,
        drop_negative_times=drop_negative_times,
        zero_check_columns=n_acc,
    )
    v = reg.values
    a = v[:, :n_acc]
    k = n_acc
    g = None
    if gravity is not None:
        g = v[:, k : k + 3]
        k += 3
    q = v[:, k : k + 4] if quaternion_xyzw is not None else None
    fs = reg.sample_rate_hz
    meta: dict[str, Any] = dict(metadata)

    # Units.
    if units is None:
        if n_acc == 3:
            units = "g" if vert.looks_like_g_units(a) else "mps2"
        else:
            med = float(np.median(np.abs(a)))
            units = "g" if 0.6 < med < 1.5 else "mps2"
        meta["units_detected"] = "g" if units == "g" else "m/s^2"
    check_acceleration_scale(a, src, vert.STANDARD_GRAVITY_MPS2 if units == "g" else 1.0)
    if units == "g":
        a = a * vert.STANDARD_GRAVITY_MPS2
    clipped = saturation_note(a, src)
    if clipped is not None:
        meta["notes"] = [*(meta.get("notes") or []), clipped]
    if g is not None:
        g = _checked_gravity(g, src)
    if q is not None:
        _check_quaternions(q, src)
    if kind == "linear" and n_acc == 3 and vert.includes_gravity(a):
        kind = "total"
    if kind == "total" and n_acc == 3 and not vert.includes_gravity(a):
        raise RecordingError(
            f"{src}: three-axis acceleration has a median magnitude of "
            f"{float(np.median(np.linalg.norm(a, axis=1))):.3g} m/s^2, not about 9.81: "
            "gravity is missing or the units are wrong"
        )

    # Vertical.
    out = np.empty(a.shape[0])
    method = ""
    approximate = False
    if n_acc == 1:
        for s in _segments(reg.time_s, fs):
            r = vert.vertical_from_column(a[s, 0], fs)
            out[s], method, approximate = r.acceleration_mps2, r.method, r.approximate
    elif g is not None and np.all(np.isfinite(g)):
        if kind == "total":
            out = vert.project_on_gravity(a, g)
        else:
            u = g / np.linalg.norm(g, axis=1, keepdims=True)
            out = np.einsum("ij,ij->i", a, u)
        method = vert.METHOD_GRAVITY
    else:
        r = None
        if q is not None and np.all(np.isfinite(q)):
            total = a if kind == "total" else None
            if total is not None:
                r = vert.vertical_from_quaternions(total, q)
            else:
                # Linear acceleration: up from either convention; choose the one
                # the accelerometer cannot check, so default to Android's.
                up = vert.up_vectors_from_quaternions(q, True)
                r = vert.Vertical(np.einsum("ij,ij->i", a, up), vert.METHOD_QUATERNION, False)
        if r is not None:
            out, method, approximate = r.acceleration_mps2, r.method, r.approximate
        elif kind == "total":
            for s in _segments(reg.time_s, fs):
                r = vert.vertical_from_lowpass(a[s], fs)
                out[s] = r.acceleration_mps2
            method, approximate = vert.METHOD_LOWPASS, True
        else:
            r = vert.vertical_from_principal_axis(a)
            out, method, approximate = r.acceleration_mps2, r.method, r.approximate
    if unused_streams:
        meta["notes"] = list(meta.get("notes") or []) + [
            f"{why}; it was not used, and the vertical is the {method}" for why in unused_streams
        ]
    meta["vertical_method"] = method
    meta["vertical_approximate"] = approximate
    meta["raw_sample_rate_hz"] = reg.timing["raw_sample_rate_hz"]
    meta["timing"] = reg.timing
    prov: dict[str, Any] = {"source": src, "reader": reader}
    p = Path(src)
    if digest and p.exists():
        prov["sha256"] = file_digest(p)
    steps = ["timing checks"]
    if reg.timing.get("resampled"):
        steps.append(f"resampled to {fs:.6g} Hz ({reg.timing['resample_method']})")
    if units == "g":
        steps.append("converted g to m/s^2")
    steps.append(f"vertical: {method}")
    prov["steps"] = steps
    return Recording(
        time_s=reg.time_s,
        acceleration_mps2=out,
        sample_rate_hz=fs,
        metadata=meta,
        provenance=prov,
    )
