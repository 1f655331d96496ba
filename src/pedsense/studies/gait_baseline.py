"""Real walking + simulated bridge: the most realistic synthetic test we can build.

The paper's walking model leaves out the body's own gait motion, which real
phones record strongly. Here a real rigid-ground walking recording supplies
that motion; the simulation supplies what the bridge adds. Because the system
is linear, the phone on a real bridge would feel (approximately) the sum.
"""

from __future__ import annotations

import os
from typing import Any

import numpy as np
from scipy.signal import resample_poly

from pedsense.errors import InputError
from pedsense.recordings.io import read_recording
from pedsense.recordings.recording import Recording
from pedsense.simulate import Scenario, Simulation, simulate
from pedsense.simulate.scenario import WalkingConfig

#: A window's cadence further than this from the whole recording's is taken for a comb error
#: (an octave), not drift: drift between 22 s windows of the Oxford walks stayed within 7 %.
WINDOW_PACING_REL = 0.15


def resample_to(rec: Recording, fs_hz: float) -> np.ndarray:
    """``rec``'s longest continuous segment resampled (anti-aliased) to ``fs_hz``."""
    seg = rec.longest_segment()
    from fractions import Fraction

    ratio = Fraction(fs_hz / seg.sample_rate_hz).limit_denominator(1000)
    x = seg.acceleration_mps2 - seg.acceleration_mps2.mean()
    return resample_poly(x, ratio.numerator, ratio.denominator)


def add_baseline(
    simulated: Recording, baseline: Recording, offset_s: float = 0.0
) -> Recording:
    """``simulated`` plus a window of the real ``baseline`` starting at ``offset_s``."""
    fs = simulated.sample_rate_hz
    base = resample_to(baseline, fs)
    start = int(round(offset_s * fs))
    n = simulated.n_samples
    if start < 0 or start + n > base.size:
        src = baseline.provenance.get("source", "baseline")
        raise InputError(
            f"{src}: baseline has {base.size / fs:.1f} s of continuous walking, "
            f"need {n / fs:.1f} s from offset {offset_s:g} s"
        )
    meta = dict(simulated.metadata)
    meta.update(
        gait_baseline=str(baseline.provenance.get("source", "")),
        gait_baseline_offset_s=offset_s,
        vertical_method=f"simulated + real baseline ({baseline.metadata.get('vertical_method', '?')})",
    )
    return Recording(
        simulated.time_s,
        simulated.acceleration_mps2 + base[start : start + n],
        fs,
        meta,
        {**simulated.provenance, "baseline": baseline.provenance.get("source")},
    )


def simulate_with_baseline(
    scenario: Scenario, baseline_path: str | os.PathLike, offset_s: float = 0.0,
    match_pacing: bool = True, column: str | None = None,
) -> tuple[Simulation, list[Recording], dict[str, Any]]:
    """Simulate ``scenario`` with each walker's pacing set to the baseline's, then add the baseline.

    The pacing is the cadence of the part of the baseline that is added: the window from
    ``offset_s`` as long as the simulation (a person's cadence drifts over a long walk, by
    4-7 % between 22 s windows of the Oxford recordings, and a simulated force comb off the
    real gait's by more than the pacing blank doubles the higher lines). Where that window
    shows no cadence, or one more than :data:`WINDOW_PACING_REL` from the whole recording's
    (twice it, in one of 26 windows of the Samsung walk), the whole recording's is used and
    the sidecar says so.

    ``column`` picks the baseline file's acceleration column where its reader cannot tell
    (:func:`pedsense.recordings.io.read_recording`'s ``column``).

    Returns the simulation, one recording per pedestrian (walkers with the
    baseline added, others unchanged) and sidecar entries describing it.
    """
    from pedsense.signal import estimate_pacing_hz

    if not any(p.activity == "walking" for p in scenario.pedestrians):
        # nothing to add it to: the sidecar would claim a baseline that is in no record
        raise InputError(f"baseline_path {baseline_path}: a gait baseline applies to walking "
                         "pedestrians; the scenario has none")
    baseline = read_recording(baseline_path, column=column)
    extra: dict[str, Any] = {"gait_baseline": {"file": str(baseline_path), "offset_s": offset_s}}
    if match_pacing:
        seg = baseline.longest_segment()
        file_fp = estimate_pacing_hz(seg)
        t0 = seg.time_s[0] + offset_s
        inside = (seg.time_s >= t0) & (seg.time_s <= t0 + scenario.resolved_duration_s())
        fp = None
        if inside.sum() >= 2:
            fp = estimate_pacing_hz(Recording(seg.time_s[inside], seg.acceleration_mps2[inside],
                                              seg.sample_rate_hz, seg.metadata, seg.provenance))
        if fp is None or (file_fp is not None and abs(fp / file_fp - 1) > WINDOW_PACING_REL):
            fp = file_fp  # no comb in the window, or a sub- or super-harmonic of the cadence
            extra["gait_baseline"]["pacing_from"] = "whole recording"
        else:
            extra["gait_baseline"]["pacing_from"] = "added window"
        if fp is None:
            raise InputError(f"{baseline_path}: no walking cadence found in the baseline recording")
        extra["gait_baseline"]["pacing_hz"] = fp
        extra["gait_baseline"]["recording_pacing_hz"] = file_fp
        data = scenario.to_dict()
        for p in data["pedestrians"]:
            if p["activity"] == "walking":
                speed = p.get("speed_mps")
                if speed is None:
                    speed = WalkingConfig.model_validate(p).resolved_speed_mps
                p.pop("gait", None)
                p["pacing_hz"] = round(float(np.clip(fp, 1.0, 3.5)), 4)
                p["speed_mps"] = speed
        scenario = Scenario.from_dict(data)
    sim = simulate(scenario)
    recs = []
    for i, p in enumerate(scenario.pedestrians):
        r = sim.recording(i)
        recs.append(add_baseline(r, baseline, offset_s) if p.activity == "walking" else r)
    return sim, recs, extra
