"""What ``pedsense inspect`` reports about a recording: a pure function over a :class:`Recording`."""

from __future__ import annotations

from typing import Any

import numpy as np

from pedsense.recordings.motion import MIN_STILL_S, STILL_RMS_MPS2, motion_summary
from pedsense.recordings.recording import Recording


def _num(x: Any) -> Any:
    """Plain JSON values; a non-finite number becomes ``None`` (strict JSON has no NaN)."""
    if isinstance(x, (np.floating, np.integer)):
        x = x.item()
    if isinstance(x, float) and not np.isfinite(x):
        return None
    if isinstance(x, dict):
        return {k: _num(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_num(v) for v in x]
    return x


def inspect_recording(recording: Recording) -> dict[str, Any]:
    """A JSON-ready summary: format, device, rates, jitter, gaps, vertical method, ...

    Keys always present: ``source``, ``format``, ``device``, ``sample_rate_hz``,
    ``raw_sample_rate_hz``, ``nyquist_hz``, ``duration_s``, ``n_samples``,
    ``segments``, ``gaps`` (start and length of each, s), ``jitter_rms``
    (relative RMS of the raw step), ``resampled``, ``vertical_method``,
    ``vertical_approximate``, ``rms_acceleration_mps2``, ``timing`` (everything
    the timing checks found and did), ``notes`` (what the reader found doubtful,
    ``metadata["notes"]``: e.g. a cut-off last line it dropped), ``motion`` (of the longest
    segment, :func:`pedsense.recordings.motion.motion_summary`: ``moving_s``, the seconds
    whose 1 s RMS reached ``moving_threshold_mps2``, the fixed threshold
    :data:`~pedsense.recordings.motion.STILL_RMS_MPS2`; ``still_s``, the longest still part
    ``[start, end]`` or ``None``; ``peak_rms_mps2``, the largest 1 s RMS measured;
    ``still_rms_mps2``, the same threshold under its old name, kept for older readers;
    ``note``, ``None`` or what the numbers do not mean: a simulated walker's or jumper's record
    holds no gait motion, :func:`simulated_motion_note`).
    """
    meta = recording.metadata
    timing = dict(meta.get("timing", {}))
    fs = recording.sample_rate_hz
    d = np.diff(recording.time_s)
    cut = np.flatnonzero(d > 2.0 / fs)
    gaps = [{"start_s": float(recording.time_s[i]), "duration_s": float(d[i])} for i in cut]
    raw = float(meta.get("raw_sample_rate_hz", fs))
    a = recording.acceleration_mps2
    with np.errstate(over="ignore", invalid="ignore"):  # huge values: rms inf, reported as None
        rms = float(np.sqrt(np.mean((a - a.mean()) ** 2)))
    report: dict[str, Any] = {
        "source": str(recording.provenance.get("source", "")),
        "format": str(meta.get("format", "unknown")),
        "device": meta.get("device"),
        "platform": meta.get("platform"),
        "start_time_utc": meta.get("start_time_utc"),
        "sample_rate_hz": float(fs),
        "raw_sample_rate_hz": raw,
        "nyquist_hz": raw / 2.0,
        "duration_s": float(recording.duration_s),
        "n_samples": int(recording.n_samples),
        "segments": len(gaps) + 1,
        "gaps": gaps,
        "jitter_rms": timing.get("jitter_rms"),
        "resampled": bool(timing.get("resampled", False)),
        "vertical_method": str(meta.get("vertical_method", "unknown")),
        "vertical_approximate": bool(meta.get("vertical_approximate", False)),
        "units_detected": meta.get("units_detected"),
        "rms_acceleration_mps2": rms,
        "sha256": recording.provenance.get("sha256"),
        "timing": {k: v for k, v in timing.items() if k != "gaps"},
        # a note that names a parameter stays a pedsense.errors.Message (a caller words it)
        "notes": [n if isinstance(n, str) else str(n) for n in meta.get("notes", [])],
        "motion": _motion(recording),
    }
    return _num(report)


#: ``motion.note`` of a simulated walker's or jumper's record: ``pedsense simulate`` gives the
#: vertical acceleration of a body model that the bridge shakes, not of a phone on a body that
#: walks or jumps (a real walk shakes a phone by 0.6-2.4 m/s^2 RMS, :mod:`~pedsense.recordings.motion`).
SIMULATED_MOTION_NOTE = (
    "a simulated {actor}'s record is the bridge's vibration as the body model feels it, "
    "without the shaking of the {actor}'s own {moves}, so no movement shows in it: this does "
    "not mean the {actor} stood still"
)
_SIMULATED_ACTORS = {"walking": ("walker", "steps"), "jumping": ("jumper", "jumps")}


def simulated_motion_note(recording: Recording) -> str | None:
    """:data:`SIMULATED_MOTION_NOTE` for a simulated walker's or jumper's record, else ``None``."""
    meta = recording.metadata
    who = _SIMULATED_ACTORS.get(str(meta.get("activity")))
    if who is None or not str(meta.get("vertical_method", "")).startswith("simulated"):
        return None
    return SIMULATED_MOTION_NOTE.format(actor=who[0], moves=who[1])


def _motion(recording: Recording) -> dict[str, Any]:
    """Where the longest segment's carrier moved and stood still (:mod:`pedsense.recordings.motion`)."""
    with np.errstate(over="ignore", invalid="ignore"):  # huge values: an RMS of inf is moving
        m = motion_summary(recording.longest_segment())
    return {"moving_s": m.moving_s, "still_s": None if m.still is None else list(m.still),
            "peak_rms_mps2": m.peak_rms_mps2, "moving_threshold_mps2": STILL_RMS_MPS2,
            "still_rms_mps2": STILL_RMS_MPS2, "note": simulated_motion_note(recording)}


def format_report(report: dict[str, Any]) -> str:
    """Human-readable lines for the terminal."""
    lines = [
        f"file:      {report['source']}",
        f"format:    {report['format']}"
        + (f" ({report['platform']})" if report.get("platform") else ""),
        f"device:    {report['device'] or 'unknown'}",
    ]
    if report.get("start_time_utc"):
        lines.append(f"start:     {report['start_time_utc']}")
    jit = report.get("jitter_rms")
    jtxt = f", raw step jitter {100 * jit:.2g} % RMS" if jit is not None else ""
    lines += [
        f"duration:  {report['duration_s']:.3f} s, {report['n_samples']} samples",
        f"rate:      {report['sample_rate_hz']:.6g} Hz"
        + (" (resampled)" if report["resampled"] else "")
        + f"; raw {report['raw_sample_rate_hz']:.6g} Hz, trusted up to {report['nyquist_hz']:.4g} Hz{jtxt}",
        f"segments:  {report['segments']}"
        + (
            " (gaps: "
            + ", ".join(
                f"{g['duration_s']:.3g} s at {g['start_s']:.3g} s" for g in report["gaps"][:5]
            )
            + (" ..." if len(report["gaps"]) > 5 else "")
            + ")"
            if report["gaps"]
            else ""
        ),
        f"vertical:  {report['vertical_method']}",
        "rms:       " + (f"{rms:.4g} m/s^2" if (rms := report["rms_acceleration_mps2"]) is not None
                             else "not finite"),
    ]
    mo = report.get("motion") or {}
    if mo.get("moving_s") is not None:
        still = mo.get("still_s")
        top = mo.get("peak_rms_mps2")
        level = mo.get("moving_threshold_mps2", mo.get("still_rms_mps2"))
        at_most = f", at most {top:.2g}" if top is not None else ""
        if not mo["moving_s"]:
            txt = (f"no movement detected (every 1 s RMS below {level:g} m/s^2{at_most})"
                   + ("" if still else f"; shorter than {MIN_STILL_S:g} s"))
        else:
            txt = (f"moved for {mo['moving_s']:.0f} s (1 s RMS {level:g} m/s^2 or more"
                   + at_most + ")"
                   + (f"; still from {still[0]:.1f} to {still[1]:.1f} s" if still
                      else f"; no still part of {MIN_STILL_S:g} s or more"))
        if mo.get("note"):
            txt += f"; {mo['note']}"
        lines.append(f"motion:    {txt}")
    t = report.get("timing", {})
    dropped = {
        "leading all-zero rows": t.get("dropped_leading_zero_rows", 0),
        "negative-time rows": t.get("dropped_negative_time_rows", 0),
        "incomplete rows": t.get("dropped_incomplete_rows", 0),
        "repeated time stamps": t.get("duplicate_time_stamps", 0),
        "reordered samples": t.get("reordered_samples", 0),
        "start-up fragment samples": t.get("dropped_fragment_samples", 0),
    }
    notes = [f"{v} {k}" for k, v in dropped.items() if v]
    if notes:
        lines.append("cleaned:   " + ", ".join(notes))
    lines += [f"note:      {n}" for n in report.get("notes", [])]
    return "\n".join(lines)
