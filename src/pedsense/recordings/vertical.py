"""Vertical (gravity-aligned) acceleration from three tilted phone axes.

Conventions: device-frame vectors follow Android's sign (specific force: a phone
lying still and flat reads ``+9.81`` on ``z``); the result is the acceleration
along the upward vertical, gravity removed, in m/s^2.

Three ways of finding "up", best first:

1. the OS gravity stream (``Gravity.csv``): exact up to the OS's sensor fusion;
2. an orientation quaternion (``Orientation.csv``), checked against the data;
3. a zero-phase low-pass of the total acceleration. This is *approximate* for
   walking: the phone rotates at the pacing rate, so part of the horizontal
   motion leaks into the estimate. The method string says so.

Pure numpy/scipy: no I/O.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

#: Standard gravity (m/s^2), used to convert ``g`` units.
STANDARD_GRAVITY_MPS2 = 9.80665
#: Cut-off of the gravity low-pass (Hz): well below walking pacing rates (1.5-2.5 Hz).
GRAVITY_LOWPASS_HZ = 0.5

METHOD_GRAVITY = "projection on OS gravity stream"
METHOD_QUATERNION = "projection on orientation quaternion"
METHOD_LOWPASS = (
    "projection on low-pass gravity estimate "
    f"({GRAVITY_LOWPASS_HZ:g} Hz, zero-phase; approximate while walking)"
)
METHOD_PRINCIPAL = (
    "principal axis of linear acceleration (no gravity reference; approximate, sign arbitrary)"
)
METHOD_GIVEN = "given vertical column"
METHOD_GIVEN_MEAN = "given vertical column, gravity removed (segment mean)"


@dataclass(frozen=True)
class Vertical:
    """A vertical acceleration and how it was obtained."""

    acceleration_mps2: np.ndarray
    method: str
    approximate: bool


def _unit(v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    norm = np.linalg.norm(v, axis=1)
    safe = np.where(norm > 0, norm, 1.0)
    return v / safe[:, None], norm


def project_on_gravity(total_mps2: np.ndarray, gravity_mps2: np.ndarray) -> np.ndarray:
    """Upward acceleration from total acceleration and a gravity vector, both in the device frame.

    ``a_up = a . g_hat - |g|``: the component along the gravity reaction, minus its size.
    """
    u, g = _unit(np.asarray(gravity_mps2, float))
    return np.einsum("ij,ij->i", np.asarray(total_mps2, float), u) - g


def up_vectors_from_quaternions(quat_xyzw: np.ndarray, device_to_world: bool = True) -> np.ndarray:
    """World "up" (z) expressed in the device frame, from unit quaternions ``(x, y, z, w)``.

    With ``device_to_world`` the quaternion rotates device vectors into an
    east-north-up frame (Android's rotation vector), so up is the third row of
    its rotation matrix; otherwise it is the conjugate rotation (third column).
    """
    q = np.asarray(quat_xyzw, float)
    n = np.linalg.norm(q, axis=1)
    q = q / np.where(n > 0, n, 1.0)[:, None]
    x, y, z, w = q.T
    if device_to_world:
        up = np.column_stack([2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)])
    else:
        up = np.column_stack([2 * (x * z + w * y), 2 * (y * z - w * x), 1 - 2 * (x * x + y * y)])
    return up


def vertical_from_quaternions(total_mps2: np.ndarray, quat_xyzw: np.ndarray) -> Vertical | None:
    """Project on the quaternion's up vector; pick the convention the data agree with.

    Quaternion conventions differ between platforms, so both are tried and the
    one whose projection of the total acceleration averages closest to +1 g is
    kept. ``None`` when neither is within 15 % of 1 g (a quaternion that does
    not describe this accelerometer).
    """
    a = np.asarray(total_mps2, float)
    best: tuple[float, np.ndarray] | None = None
    for conv in (True, False):
        up = up_vectors_from_quaternions(quat_xyzw, conv)
        proj = np.einsum("ij,ij->i", a, up)
        err = abs(float(np.median(proj)) - STANDARD_GRAVITY_MPS2)
        if best is None or err < best[0]:
            best = (err, proj)
    assert best is not None
    if best[0] > 0.15 * STANDARD_GRAVITY_MPS2:
        return None
    proj = best[1]
    # Gravity's size: the mean projection (calibration offsets make |a| differ from 9.81).
    return Vertical(proj - float(np.mean(proj)), METHOD_QUATERNION, False)


def lowpass(
    x: np.ndarray, sample_rate_hz: float, cutoff_hz: float = GRAVITY_LOWPASS_HZ
) -> np.ndarray:
    """Zero-phase (forward-backward) 4th-order Butterworth low-pass along axis 0.

    Records too short for the filter get their mean instead. Fast records are
    block-averaged down to about 40 cut-off frequencies first and the result is
    interpolated back (the output is smooth on that scale anyway); an hour at
    400 Hz is then filtered in milliseconds.
    """
    from scipy import signal

    x = np.asarray(x, float)
    if cutoff_hz >= sample_rate_hz / 2:
        return x.copy()
    q = int(sample_rate_hz // (40.0 * cutoff_hz))
    if q >= 2 and x.shape[0] >= 4 * q:
        m = x.shape[0] // q
        blocks = x[: m * q].reshape(m, q, *x.shape[1:]).mean(axis=1)
        centres = np.arange(m) * q + (q - 1) / 2.0
        low = lowpass(blocks, sample_rate_hz / q, cutoff_hz)
        idx = np.arange(x.shape[0], dtype=float)
        if low.ndim == 1:
            return np.interp(idx, centres, low)
        return np.column_stack([np.interp(idx, centres, low[:, j]) for j in range(low.shape[1])])
    sos = signal.butter(4, cutoff_hz, fs=sample_rate_hz, output="sos")
    pad = int(min(x.shape[0] - 1, 3 * sample_rate_hz / cutoff_hz))
    if x.shape[0] < 2 * sample_rate_hz / cutoff_hz:
        return np.broadcast_to(x.mean(axis=0), x.shape).copy()
    # Even (mirror) padding keeps the local mean at the ends; odd padding would
    # pull the estimate towards the end sample, a walking peak or trough.
    return signal.sosfiltfilt(sos, x, axis=0, padtype="even", padlen=pad)


def vertical_from_lowpass(
    total_mps2: np.ndarray, sample_rate_hz: float, cutoff_hz: float = GRAVITY_LOWPASS_HZ
) -> Vertical:
    """Project on a zero-phase low-pass estimate of gravity (approximate while walking).

    Only the *direction* of the low-pass is used; the size of gravity is taken
    as the mean of the projection over the segment (a walker's mean vertical
    acceleration is zero). The low-pass's own magnitude is biased near the ends
    of a record by the large walking oscillation, its direction much less.
    """
    a = np.asarray(total_mps2, float)
    u, _ = _unit(lowpass(a, sample_rate_hz, cutoff_hz))
    p = np.einsum("ij,ij->i", a, u)
    return Vertical(p - float(np.mean(p)), METHOD_LOWPASS, True)


def vertical_from_principal_axis(linear_mps2: np.ndarray) -> Vertical:
    """Last resort for gravity-free three-axis data: the axis of largest variance."""
    a = np.asarray(linear_mps2, float)
    c = a - a.mean(axis=0)
    _, _, vt = np.linalg.svd(c[:: max(1, c.shape[0] // 20000)], full_matrices=False)
    return Vertical(c @ vt[0], METHOD_PRINCIPAL, True)


def vertical_from_column(acc: np.ndarray, sample_rate_hz: float) -> Vertical:
    """A single vertical column: remove gravity if it is in there.

    A column averaging about +-1 g holds gravity: it is removed as the segment
    mean, after orienting the column so that gravity reads positive (so an
    inverted axis still comes out upward positive). A column averaging near
    zero is taken as is.
    """
    a = np.asarray(acc, float)
    med = float(np.median(a))
    if abs(med) > 0.5 * STANDARD_GRAVITY_MPS2:
        p = np.sign(med) * a
        return Vertical(p - float(np.mean(p)), METHOD_GIVEN_MEAN, False)
    return Vertical(a.copy(), METHOD_GIVEN, False)


def median_norm(vectors: np.ndarray, max_samples: int = 50_000) -> float:
    """Median length of the row vectors (on an evenly spaced subsample of long records)."""
    v = np.asarray(vectors, float)
    v = v[:: max(1, v.shape[0] // max_samples)]
    # scaled by the largest component, so that huge (corrupt) values do not overflow
    scale = float(np.max(np.abs(v))) if v.size else 0.0
    if not 0.0 < scale < np.inf:
        return scale
    u = v / scale
    return scale * float(np.median(np.sqrt(np.einsum("ij,ij->i", u, u))))


def looks_like_g_units(vectors: np.ndarray) -> bool:
    """True when a three-axis total acceleration has a median norm near 1 (units of g)."""
    return 0.6 < median_norm(vectors) < 1.5


def includes_gravity(vectors: np.ndarray) -> bool:
    """True when three-axis data in m/s^2 carry gravity (median norm near 9.81)."""
    return 0.6 * STANDARD_GRAVITY_MPS2 < median_norm(vectors) < 1.5 * STANDARD_GRAVITY_MPS2
