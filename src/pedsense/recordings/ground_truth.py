"""Ground-truth walking cadence from step annotations (for validating pacing estimates).

Steps ÷ whole duration is biased low when the walker stands still at the start
and end. Here the cadence is the inverse of the *robust mean step interval
while walking*: consecutive step instants give intervals; intervals far from
the median (standing, turning, a missed or doubled detection) are left out; the
rest are averaged. The mean (not the median) is used because annotation
clocks are often coarse, which makes the interval distribution lumpy (e.g.
0.50 s and 0.60 s only), so its median can sit on one lump.

Readers for the Oxford step-counter data set (Oxford-step-counter/DataSet on
GitHub, CC BY 4.0) are included: its validation files carry a ground-truth
step count per accelerometer row, its optimisation folders a ``stepcounter.csv``
of foot-switch states (timestamp in ns, right foot, left foot).
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from pedsense.errors import RecordingError

#: Intervals outside this band around the median interval are not walking.
WALKING_BAND = (0.5, 1.5)


def step_times_from_counts(time_s: np.ndarray, counts: np.ndarray) -> np.ndarray:
    """Instants where a cumulative step count increases (one instant per step counted)."""
    t = np.asarray(time_s, float)
    c = np.asarray(counts, float)
    inc = np.diff(c)
    idx = np.flatnonzero(inc > 0) + 1
    reps = np.round(inc[idx - 1]).astype(int)
    return np.repeat(t[idx], np.maximum(reps, 1))


def contact_onsets(time_s: np.ndarray, state: np.ndarray) -> np.ndarray:
    """Instants where a foot-contact switch goes from 0 to 1 (heel strikes of that foot)."""
    t = np.asarray(time_s, float)
    s = np.asarray(state) > 0
    return t[np.flatnonzero(s[1:] & ~s[:-1]) + 1]


def walking_intervals(
    event_times_s: np.ndarray, band: tuple[float, float] = WALKING_BAND
) -> np.ndarray:
    """Intervals between consecutive events that lie within ``band`` × their median."""
    t = np.sort(np.asarray(event_times_s, float))
    d = np.diff(t)
    d = d[d > 0]
    if d.size < 3:
        raise ValueError("need at least 4 distinct events to estimate a cadence")
    m = float(np.median(d))
    return d[(d >= band[0] * m) & (d <= band[1] * m)]


def cadence_hz(event_times_s: np.ndarray, steps_per_interval: int = 1) -> float:
    """Walking cadence (steps/s) = ``steps_per_interval`` / robust mean interval.

    Use ``steps_per_interval=2`` for one foot's contacts (stride intervals).
    """
    return steps_per_interval / float(np.mean(walking_intervals(event_times_s)))


def oxford_validation_step_times(path: str | os.PathLike) -> np.ndarray:
    """Ground-truth step instants (s since the first row) of an Oxford validation CSV.

    Columns: timestamp (ns since boot), ax, ay, az, algorithm steps, ground-truth
    steps, hardware steps.
    """
    path = Path(path)
    data = _load_int_table(path, 7)
    t = (data[:, 0] - data[0, 0]) * 1e-9
    return step_times_from_counts(t, data[:, 5])


def oxford_stepcounter_strides(path: str | os.PathLike) -> tuple[np.ndarray, np.ndarray]:
    """Right- and left-foot contact onsets (s, shared origin) from an Oxford ``stepcounter.csv``."""
    path = Path(path)
    data = _load_int_table(path, 3)
    t = (data[:, 0] - data[0, 0]) * 1e-9
    return contact_onsets(t, data[:, 1]), contact_onsets(t, data[:, 2])


def _load_int_table(path: Path, n_cols: int) -> np.ndarray:
    import pandas as pd

    try:
        frame = pd.read_csv(path, header=None)
    except (OSError, ValueError) as exc:
        raise RecordingError(f"{path}: cannot read ({exc})") from exc
    if frame.shape[1] != n_cols:
        raise RecordingError(f"{path}: expected {n_cols} columns, found {frame.shape[1]}")
    t = frame.iloc[:, 0].to_numpy(dtype=np.int64)
    rest = frame.iloc[:, 1:].to_numpy(dtype=float)
    out = np.empty((frame.shape[0], n_cols), dtype=float)
    out[:, 0] = 0.0
    out[:, 1:] = rest
    # Keep the clock exact: difference in int64 before going to float.
    out[:, 0] = (t - t[0]).astype(float)
    out[0, 0] = 0.0
    return out
