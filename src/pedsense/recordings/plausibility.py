"""Could a phone accelerometer have measured this, and is there enough of it to analyse?

The timing checks (:mod:`pedsense.recordings.timing`) look at the clock; these
look at the values. Every reader's output passes :func:`check_analysable`
(``read_recording`` calls it), and the phone readers check the raw axes with
:func:`check_acceleration_scale` before extracting the vertical, so a wrong
unit is named instead of analysed.
"""

from __future__ import annotations

import numpy as np

from pedsense.errors import RecordingError
from pedsense.recordings.recording import Recording
from pedsense.recordings.vertical import STANDARD_GRAVITY_MPS2, median_norm

#: Shortest continuous stretch (s) worth analysing: a resolution of 0.25 Hz. A
#: short crossing is still a crossing (15 m at a jog take 4.3 s) and adds to a
#: crowd even when it cannot resolve a mode on its own: on the paper's walking
#: example (pacing 2 Hz, first mode 3.59 Hz) the first mode is found from 8 s on
#: and lost at 5 s.
MIN_DURATION_S = 4.0
#: Slowest and fastest plausible sample rates (Hz) of a recording: phone accelerometers run
#: between these, and a file whose clock gives a rate outside them has its time in the wrong
#: unit (ns or ms read as s) or is no accelerometer record. Generic CSVs guess the time unit
#: from this range; pedsense CSVs are refused outside it.
MIN_SAMPLE_RATE_HZ = 5.0
MAX_SAMPLE_RATE_HZ = 5000.0
#: Largest plausible |acceleration| (m/s^2), about 100 g. Phone accelerometers
#: saturate at 2 to 16 g; anything far beyond is a wrong unit or corrupt data.
MAX_ABS_ACCELERATION_MPS2 = 1000.0
#: A vertical whose range is below this (m/s^2) is constant: no signal at all.
CONSTANT_RANGE_MPS2 = 1e-9


def _near(value: float, target: float) -> bool:
    return 0.6 * target < value < 1.5 * target


def check_acceleration_scale(acc: np.ndarray, source: str, to_mps2: float = 1.0) -> None:
    """Refuse phone axes (or one vertical column) whose size no phone accelerometer gives.

    ``acc`` is ``(n, 3)`` or ``(n, 1)`` in the file's units; ``to_mps2`` converts
    them to m/s^2 (``9.80665`` for g). A median size near 1000 g (mm/s^2) or
    near 1000 in file units (milli-g) is named as such; anything beyond
    :data:`MAX_ABS_ACCELERATION_MPS2` is refused. Python floats are used for the
    scalars, so even 1e300 values give a message, not an overflow warning.
    """
    a = np.asarray(acc, float)
    if a.ndim == 1:
        a = a[:, None]
    if a.size == 0:
        return
    med = median_norm(a) if a.shape[1] > 1 else float(np.median(np.abs(a)))
    what = "three-axis acceleration" if a.shape[1] > 1 else "the acceleration column"
    if _near(med, 1000.0 * STANDARD_GRAVITY_MPS2):
        raise RecordingError(
            f"{source}: {what} has a median magnitude of {med:.4g}, about 1000 x g: "
            "the values look like mm/s^2; convert them to m/s^2 (or g)"
        )
    if _near(med, 1000.0):
        unit = "milli-g" if a.shape[1] > 1 else "milli-g (or mm/s^2 without gravity)"
        raise RecordingError(
            f"{source}: {what} has a median magnitude of {med:.4g}, about 1000: "
            f"the values look like {unit}; convert them to m/s^2 (or g)"
        )
    peak = float(np.max(np.abs(a))) * float(to_mps2)
    if not peak <= MAX_ABS_ACCELERATION_MPS2:
        raise RecordingError(
            f"{source}: acceleration reaches {peak:.3g} m/s^2 ({peak / STANDARD_GRAVITY_MPS2:.3g} g); "
            "a phone accelerometer measures at most about 16 g: wrong units or corrupt values"
        )


#: An axis that sits at its extreme value this big (m/s^2, 1.9 g) in a run of samples has hit
#: the end of the accelerometer's range (2, 4, 8 or 16 g).
SATURATION_MIN_MPS2 = 1.9 * STANDARD_GRAVITY_MPS2


def saturation_note(acc_mps2: np.ndarray, source: str) -> str | None:
    """A note when an axis of ``acc_mps2`` (``(n, k)``, m/s^2) saturated: its largest (or
    smallest) value, at least :data:`SATURATION_MIN_MPS2` in size, recurs exactly in 3 or more
    samples with two of them in a row (a clipped, flat top); else ``None``. Clipping adds
    harmonics of whatever shook the phone, which no bridge has; the record is still read."""
    a = np.asarray(acc_mps2, float)
    if a.ndim == 1:
        a = a[:, None]
    found = []
    for j in range(a.shape[1]):
        col = a[:, j]
        for e in (float(np.max(col)), float(np.min(col))):
            if not abs(e) >= SATURATION_MIN_MPS2:
                continue
            at = col == e
            n = int(at.sum())
            if n >= 3 and bool(np.any(at[1:] & at[:-1])):
                found.append((n, j, e))
    if not found:
        return None
    n, j, e = max(found)
    axis = "xyz"[j] if a.shape[1] == 3 else f"column {j + 1}"
    total = sum(f[0] for f in found)
    return (f"{source}: the accelerometer saturated: {axis} stays at {e:.4g} m/s^2 "
            f"({e / STANDARD_GRAVITY_MPS2:.3g} g, the end of its range) in {n} samples"
            + (f" ({total} at a range end on all axes)" if total > n else "")
            + f", {total / a.shape[0]:.1%} of the record; the signal is clipped there, which "
            "adds harmonics of what shook the phone that are no bridge modes")


def check_analysable(rec: Recording) -> Recording:
    """Refuse a record that is implausibly large, constant, or too short to identify from.

    The longest continuous segment (what identification analyses) must last at
    least :data:`MIN_DURATION_S`. Returns ``rec`` unchanged.
    """
    src = rec.provenance.get("source", "recording")
    a = rec.acceleration_mps2
    peak = float(np.max(np.abs(a)))
    if not peak <= MAX_ABS_ACCELERATION_MPS2:
        raise RecordingError(
            f"{src}: acceleration reaches {peak:.3g} m/s^2 ({peak / STANDARD_GRAVITY_MPS2:.3g} g); "
            "a phone accelerometer measures at most about 16 g: wrong units or corrupt values"
        )
    if float(np.max(a)) - float(np.min(a)) <= CONSTANT_RANGE_MPS2:
        raise RecordingError(
            f"{src}: the vertical acceleration is constant (it never changes): no signal to "
            "analyse (a stuck sensor?)"
        )
    seg = rec.longest_segment()
    if seg.duration_s < MIN_DURATION_S:
        where = " (its longest continuous stretch)" if seg.n_samples < rec.n_samples else ""
        raise RecordingError(
            f"{src}: too short to analyse: {seg.duration_s:.3g} s{where}, {seg.n_samples} samples "
            f"at {rec.sample_rate_hz:.4g} Hz; identification needs at least {MIN_DURATION_S:g} s"
        )
    return rec
