"""Real phone recordings in ../shared/recordings (walking on rigid ground).

Data: Oxford step-counter DataSet (Oxford-step-counter/DataSet on GitHub), CC BY 4.0.
The files are read unchanged; these tests check that the readers cope with them
(no header, nanosecond clocks, leading all-zero rows, extra integer columns,
jittery clocks) and that the vertical acceleration they produce carries the
walking cadence given by the data set's ground truth.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy import signal

from pedsense.recordings import inspect_recording, read_recording
from pedsense.recordings.ground_truth import (
    cadence_hz,
    oxford_stepcounter_strides,
    oxford_validation_step_times,
)

OXFORD = "oxford-step-counter"
VALIDATION = [
    "validation/user1_hand_1506421989895.csv",
    "validation/user2_frontpocket_1506422217391.csv",
]
OPTIMISATION = [
    "optimisation/Pixel_Jamie_Hard_InHand_1",
    "optimisation/Samsung_Carmelo_Hard_FrontPocket_1",
]

# file -> (raw rate Hz, axis columns (1-based), leading zero rows)
EXPECTED = {
    VALIDATION[0]: (100.0, [2, 3, 4], 1),
    VALIDATION[1]: (101.9, [2, 3, 4], 0),
    OPTIMISATION[0] + "/accelerometer.csv": (405.7, [3, 4, 5], 0),
    OPTIMISATION[1] + "/accelerometer.csv": (213.4, [3, 4, 5], 0),
}


def ground_truth_cadence(recordings_dir, name: str) -> float:
    """Cadence (Hz) from the ground truth: validation step counts, or foot-switch strides."""
    base = recordings_dir / OXFORD
    if name.startswith("validation/"):
        return cadence_hz(oxford_validation_step_times(base / name))
    folder = name.rsplit("/", 1)[0] if name.endswith(".csv") else name
    right, left = oxford_stepcounter_strides(base / folder / "stepcounter.csv")
    return 0.5 * (cadence_hz(right, 2) + cadence_hz(left, 2))


def spectral_pacing(rec) -> float:
    """Strongest spectral line between 1.2 and 2.6 Hz (Welch, 60 s windows, parabolic refinement)."""
    fs = rec.sample_rate_hz
    a = rec.longest_segment().acceleration_mps2
    f, p = signal.welch(a - a.mean(), fs=fs, nperseg=min(a.size, int(60 * fs)))
    band = np.flatnonzero((f > 1.2) & (f < 2.6))
    k = band[np.argmax(p[band])]
    y0, y1, y2 = np.log(p[k - 1 : k + 2])
    return float(f[k] + 0.5 * (y0 - y2) / (y0 - 2 * y1 + y2) * (f[1] - f[0]))


@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_real_recording_reads(recordings_dir, name):
    path = recordings_dir / OXFORD / name
    rec = read_recording(path)
    rate, axes, zeros = EXPECTED[name]
    meta = rec.metadata
    assert meta["format"] == "csv"
    assert meta["time_unit"] == "ns"
    assert meta["columns"]["acceleration"] == axes
    assert meta["units_detected"] == "m/s^2"
    assert meta["raw_sample_rate_hz"] == pytest.approx(rate, rel=5e-3)
    assert meta["timing"]["dropped_leading_zero_rows"] == zeros
    assert "low-pass" in meta["vertical_method"] and meta["vertical_approximate"] is True
    assert rec.duration_s > 150
    # Walking: vertical acceleration of order 1-5 m/s^2 RMS, mean zero.
    rms = float(np.std(rec.acceleration_mps2))
    assert 0.5 < rms < 8.0
    assert abs(float(np.mean(rec.acceleration_mps2))) < 0.05
    report = inspect_recording(rec)
    assert report["segments"] == 1 and report["duration_s"] == pytest.approx(rec.duration_s)


def test_samsung_background_recording_timing(recordings_dir):
    """The Samsung front-pocket file (app in background, see its notes.txt).

    Its clock shows no gap longer than twice the median step, but it is very
    irregular (steps from 1.5 ms to 9.8 ms, ~11 % repeated values), so the
    reader resamples it onto a uniform grid at its mean rate rather than
    trusting the raw time stamps.
    """
    rec = read_recording(recordings_dir / OXFORD / OPTIMISATION[1] / "accelerometer.csv")
    tm = rec.metadata["timing"]
    assert tm["resampled"] is True
    assert tm["jitter_rms"] > 0.1
    assert tm["max_step_s"] < 2 * tm["median_step_s"]
    assert rec.sample_rate_hz == pytest.approx(
        213.4, rel=2e-3
    )  # mean rate, not 1/median (201.6 Hz)


def test_pixel_start_up_samples(recordings_dir):
    """The Pixel file starts with a few 50 Hz samples before its 405 Hz stream."""
    rec = read_recording(recordings_dir / OXFORD / OPTIMISATION[0] / "accelerometer.csv")
    assert 0 < rec.metadata["timing"]["dropped_fragment_samples"] < 10
    assert len(rec.segments()) == 1


@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_vertical_carries_ground_truth_cadence(recordings_dir, name):
    """Independent of pedsense.signal: the vertical's strongest line sits at the true cadence (3 %)."""
    rec = read_recording(recordings_dir / OXFORD / name)
    truth = ground_truth_cadence(recordings_dir, name)
    assert 1.4 < truth < 2.1
    assert spectral_pacing(rec) == pytest.approx(truth, rel=0.03)


def test_ground_truth_cadences(recordings_dir):
    """Robust mean step interval while walking; steps / duration would be biased by standing still."""
    got = {name: ground_truth_cadence(recordings_dir, name) for name in sorted(EXPECTED)}
    expected = {
        VALIDATION[0]: 1.692,
        VALIDATION[1]: 1.759,
        OPTIMISATION[0] + "/accelerometer.csv": 1.793,
        OPTIMISATION[1] + "/accelerometer.csv": 1.593,
    }
    for k, v in expected.items():
        assert got[k] == pytest.approx(v, abs=2e-3), k


def test_a_folder_named_like_sensor_logger_but_without_its_header_says_what_to_read(
        recordings_dir, run_cli):
    """The Oxford Pixel folder holds `accelerometer.csv` (headerless) and `stepcounter.csv`:
    its lower-case name made it a "Sensor Logger export" that then failed on a missing
    header. It is no export; the one-line error names the files to read instead."""
    folder = recordings_dir / "oxford-step-counter" / "optimisation" / "Pixel_Jamie_Hard_InHand_1"
    res = run_cli("inspect", folder)
    assert res.code == 2
    assert res.err.count("\n") == 1, res.err
    assert "accelerometer.csv has no Sensor Logger header" in res.err
    assert "read one file itself: accelerometer.csv, stepcounter.csv" in res.err
    assert run_cli("inspect", folder / "accelerometer.csv").code == 0
