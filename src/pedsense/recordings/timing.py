"""Timing checks for phone recordings: clean the clock, find gaps, resample only when needed.

Phones do not sample on a perfect grid. What goes wrong in practice (GUIDE §7):
an all-zero first row, negative ``seconds_elapsed``, a few samples out of order
or repeated, pause gaps, different rates within one file, and spreadsheet
re-saves that round the clock to 0.1 s. :func:`regularise` handles the benign
cases, refuses the destructive ones with an explanation, and returns samples
that satisfy :class:`~pedsense.recordings.recording.Recording`'s contract:
strictly increasing, uniform within each continuous segment.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from pedsense.errors import RecordingError

#: A step longer than this many median steps is a gap.
MAX_GAP_FACTOR = 2.0
#: Relative RMS step jitter below which raw time stamps are kept as they are.
JITTER_TOLERANCE = 0.01
#: Largest drift from an ideal grid (in sample steps) for keeping raw time stamps.
GRID_DRIFT_TOLERANCE = 0.25
#: Segments shorter than this many samples are dropped (start-up transients).
MIN_SEGMENT_SAMPLES = 8
#: Larger fractions of repeated time stamps mean the clock was destroyed.
MAX_DUPLICATE_FRACTION = 0.05
#: Largest fraction of backward steps that is repaired by sorting.
MAX_BACKWARD_FRACTION = 0.01


@dataclass(frozen=True)
class Regularised:
    """Output of :func:`regularise`.

    Attributes
    ----------
    time_s
        Strictly increasing sample times (s), uniform within each segment.
    values
        The channels, shape ``(n, k)``, at ``time_s``.
    sample_rate_hz
        Rate of ``time_s`` within segments.
    timing
        What was found and done (raw rate, jitter, gaps, dropped rows, ...).
    """

    time_s: np.ndarray
    values: np.ndarray
    sample_rate_hz: float
    timing: dict[str, Any] = field(default_factory=dict)


def _fail(source: str, problem: str) -> RecordingError:
    return RecordingError(f"{source}: {problem}")


def _drop_missing(t: np.ndarray, v: np.ndarray, source: str) -> tuple[np.ndarray, np.ndarray, int]:
    """Drop blank rows and a truncated last row; refuse NaNs elsewhere."""
    bad = ~np.isfinite(t) | ~np.all(np.isfinite(v), axis=1)
    if not bad.any():
        return t, v, 0
    blank = np.all(~np.isfinite(v), axis=1) & ~np.isfinite(t)
    drop = blank.copy()
    if bad[-1]:
        drop[-1] = True  # an interrupted write leaves a short last line
    rest = bad & ~drop
    if rest.any():
        first = int(np.flatnonzero(rest)[0])
        raise _fail(
            source,
            f"{int(rest.sum())} row(s) with missing, NaN or non-numeric values "
            f"(first at data row {first + 1})",
        )
    keep = ~drop
    return t[keep], v[keep], int(drop.sum())


def _segment_bounds(t: np.ndarray, threshold_s: float) -> np.ndarray:
    cuts = np.flatnonzero(np.diff(t) > threshold_s)
    return np.concatenate(([0], cuts + 1, [t.size]))


def regularise(
    time_s: np.ndarray,
    values: np.ndarray,
    source: str,
    *,
    drop_negative_times: bool = True,
    drop_leading_zeros: bool = True,
    zero_check_columns: int | None = None,
    max_gap_factor: float = MAX_GAP_FACTOR,
) -> Regularised:
    """Check and clean a recording's clock; resample onto a uniform grid only if needed.

    Parameters
    ----------
    time_s
        Raw sample times in seconds (any origin), one per row of ``values``.
    values
        Channels, shape ``(n,)`` or ``(n, k)``.
    source
        File name used in error messages.
    drop_negative_times
        Drop rows with ``time_s < 0`` (Sensor Logger's pre-start samples).
    drop_leading_zeros
        Drop leading rows whose channels are all exactly zero (sensor warm-up).
    zero_check_columns
        Only the first this many channels are looked at for the all-zero test
        (the accelerometer, not auxiliary streams interpolated onto it).
    max_gap_factor
        A step longer than ``max_gap_factor`` median steps is a gap.

    Steps: drop blank rows and a truncated last row (NaNs elsewhere are refused),
    drop leading all-zero rows and negative times, repair a few out-of-order
    samples by sorting (refuse a clock that runs backwards more than that), drop
    repeated time stamps (refuse a clock whose precision was destroyed), split
    at gaps, drop start-up fragments shorter than :data:`MIN_SEGMENT_SAMPLES`,
    and keep the raw time stamps when they are uniform to within
    :data:`JITTER_TOLERANCE`; otherwise interpolate linearly onto a grid at the
    raw sensor rate (never faster, so no content above the raw Nyquist
    frequency is invented).
    """
    t = np.asarray(time_s, dtype=float).ravel()
    v = np.asarray(values, dtype=float)
    if v.ndim == 1:
        v = v[:, None]
    if v.shape[0] != t.size:
        raise _fail(source, f"{t.size} time stamps but {v.shape[0]} rows of values")
    info: dict[str, Any] = {"raw_rows": int(t.size)}
    if t.size == 0:
        raise _fail(source, "no data rows")
    t, v, n_missing = _drop_missing(t, v, source)
    info["dropped_incomplete_rows"] = n_missing
    n_zero = 0
    if drop_leading_zeros and t.size:
        nz = np.flatnonzero(np.any(v[:, :zero_check_columns] != 0.0, axis=1))
        if not nz.size:
            raise _fail(
                source,
                f"every row's acceleration is exactly 0 ({t.size} rows): the sensor gave no "
                "data (was it off, or did the app lack access to it?)",
            )
        n_zero = int(nz[0])
        t, v = t[n_zero:], v[n_zero:]
    info["dropped_leading_zero_rows"] = n_zero
    n_neg = 0
    if drop_negative_times and t.size and np.any(t < 0):
        keep = t >= 0
        n_neg = int((~keep).sum())
        t, v = t[keep], v[keep]
    info["dropped_negative_time_rows"] = n_neg
    if t.size < 2:
        raise _fail(source, f"only {t.size} usable data row(s); a recording needs many samples")

    dt = np.diff(t)
    back = dt < 0
    n_back = int(back.sum())
    if n_back:
        pos = dt[dt > 0]
        step = float(np.median(pos)) if pos.size else 0.0
        worst = float(-dt[back].min())
        if n_back > max(1, MAX_BACKWARD_FRACTION * dt.size) or step == 0 or worst > 10 * step:
            raise _fail(
                source,
                f"clock is not monotonic: time goes backwards {n_back} time(s) "
                f"(largest jump back {worst:.3g} s); cannot order the samples",
            )
        order = np.argsort(t, kind="stable")
        t, v = t[order], v[order]
        dt = np.diff(t)
    info["reordered_samples"] = n_back

    dup = dt == 0
    n_dup = int(dup.sum())
    if n_dup > MAX_DUPLICATE_FRACTION * dt.size:
        pos = dt[dt > 0]
        steps = np.unique(np.round(pos, 9))[:3]
        seen = ", ".join(f"{s:g} s" for s in steps) if steps.size else "none"
        raise _fail(
            source,
            f"clock precision destroyed: {n_dup / dt.size:.0%} of time steps are 0 s "
            f"(other steps: {seen}); the time column was probably rounded, e.g. by a "
            "spreadsheet re-save; export the original file from the app again",
        )
    if n_dup:
        keep = np.concatenate(([True], ~dup))
        t, v = t[keep], v[keep]
        dt = np.diff(t)
    info["duplicate_time_stamps"] = n_dup
    if t.size < 2:
        raise _fail(source, "fewer than 2 distinct time stamps")

    step = float(np.median(dt))
    info["median_step_s"] = step
    bounds = _segment_bounds(t, max_gap_factor * step)
    segs = [(int(lo), int(hi)) for lo, hi in zip(bounds[:-1], bounds[1:], strict=True)]
    short = [(lo, hi) for lo, hi in segs if hi - lo < MIN_SEGMENT_SAMPLES]
    segs = [(lo, hi) for lo, hi in segs if hi - lo >= MIN_SEGMENT_SAMPLES]
    info["dropped_fragment_samples"] = int(sum(hi - lo for lo, hi in short))
    if not segs:
        raise _fail(
            source,
            f"no continuous stretch of {MIN_SEGMENT_SAMPLES} or more samples "
            f"(median step {step:.3g} s, {len(short)} fragments)",
        )
    rates = np.array([(hi - lo - 1) / (t[hi - 1] - t[lo]) for lo, hi in segs])
    durs = np.array([t[hi - 1] - t[lo] for lo, hi in segs])
    dominant = float(rates[int(np.argmax(durs))])
    same_rate = np.all(np.abs(rates / dominant - 1.0) <= 0.005)
    raw_rate = (
        float(np.sum([hi - lo - 1 for lo, hi in segs]) / durs.sum()) if same_rate else dominant
    )
    info["raw_sample_rate_hz"] = raw_rate
    info["nyquist_hz"] = raw_rate / 2.0
    if not np.all(np.abs(rates / dominant - 1.0) <= 0.02):
        info["segment_rates_hz"] = [float(r) for r in rates]

    inner = np.concatenate([np.diff(t[lo:hi]) for lo, hi in segs])
    jitter = float(np.std(inner) / np.mean(inner))
    drift = 0.0
    for (lo, hi), r in zip(segs, rates, strict=True):
        ideal = t[lo] + np.arange(hi - lo) / r
        drift = max(drift, float(np.max(np.abs(t[lo:hi] - ideal)) * r))
    info["jitter_rms"] = jitter
    info["grid_drift_steps"] = drift
    info["min_step_s"] = float(inner.min())
    info["max_step_s"] = float(inner.max())

    uniform = jitter <= JITTER_TOLERANCE and drift <= GRID_DRIFT_TOLERANCE and same_rate
    if uniform:
        idx = np.concatenate([np.arange(lo, hi) for lo, hi in segs])
        t_out, v_out, fs = t[idx], v[idx], raw_rate
        info["resampled"] = False
    else:
        fs = raw_rate
        # Gaps that would be too short to see at the output rate are bridged.
        merged: list[list[int]] = [list(segs[0])]
        for lo, hi in segs[1:]:
            if t[lo] - t[merged[-1][1] - 1] <= 2.5 / fs:
                merged[-1][1] = hi
            else:
                merged.append([lo, hi])
        ts, vs = [], []
        for lo, hi in merged:
            tt = t[lo:hi]
            n_out = int(np.floor((tt[-1] - tt[0]) * fs + 1e-9)) + 1
            grid = tt[0] + np.arange(n_out) / fs
            ts.append(grid)
            vs.append(
                np.column_stack([np.interp(grid, tt, v[lo:hi, j]) for j in range(v.shape[1])])
            )
        t_out, v_out = np.concatenate(ts), np.concatenate(vs)
        info["resampled"] = True
        info["resample_method"] = "linear interpolation at the raw rate"
    info["gaps"] = gap_list(t_out, fs)
    info["segments"] = len(info["gaps"]) + 1
    return Regularised(time_s=t_out, values=v_out, sample_rate_hz=float(fs), timing=info)


def gap_list(
    time_s: np.ndarray, sample_rate_hz: float, max_gap_factor: float = MAX_GAP_FACTOR
) -> list[dict[str, float]]:
    """Gaps of a uniform-within-segments time axis: start time (s) and length (s) of each."""
    d = np.diff(time_s)
    idx = np.flatnonzero(d > max_gap_factor / sample_rate_hz)
    return [{"start_s": float(time_s[i]), "duration_s": float(d[i])} for i in idx]


def require_bandwidth(recording: Any, max_frequency_hz: float) -> None:
    """Refuse to analyse content above the raw sensor's Nyquist frequency.

    ``recording`` is a :class:`~pedsense.recordings.recording.Recording`; its
    ``metadata["raw_sample_rate_hz"]`` (else its sample rate) bounds what can be
    trusted. Raises :class:`RecordingError` naming the file when
    ``max_frequency_hz`` is above half that rate.
    """
    raw = float(recording.metadata.get("raw_sample_rate_hz", recording.sample_rate_hz))
    if max_frequency_hz > raw / 2.0:
        src = recording.provenance.get("source", "recording")
        raise RecordingError(
            f"{src}: sampled at {raw:.4g} Hz, so nothing above {raw / 2:.4g} Hz (Nyquist) can be "
            f"trusted; the requested band reaches {max_frequency_hz:.4g} Hz"
        )
