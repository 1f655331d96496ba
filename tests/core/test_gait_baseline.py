"""Real walking + simulated bridge (`simulate --gait-baseline`).

Uses the Oxford step-counter DataSet (Oxford-step-counter/DataSet on GitHub), CC BY 4.0.
"""

import json

import numpy as np
import pytest

from pedsense.recordings.io import read_recording
from pedsense.recordings.pedsense_csv import read_pedsense_csv
from pedsense.simulate import Scenario
from pedsense.studies.gait_baseline import add_baseline, resample_to, simulate_with_baseline


@pytest.fixture
def walk_file(recordings_dir):
    return recordings_dir / "oxford-step-counter/validation/user1_hand_1506421989895.csv"


def test_baseline_is_added_sample_for_sample_and_pacing_is_matched(walk_file):
    sc = Scenario.from_dict({"pedestrians": [{"activity": "walking", "gait": "normal"}]})
    sim, recs, extra = simulate_with_baseline(sc, walk_file, offset_s=10.0)
    fp = extra["gait_baseline"]["pacing_hz"]
    # ground-truth cadence of this file is 1.692 Hz (tests/recordings/test_real_pacing.py)
    assert fp == pytest.approx(1.692, rel=0.03)
    assert sim.scenario.pedestrians[0].pacing_hz == pytest.approx(fp, abs=1e-4)
    assert sim.scenario.pedestrians[0].speed_mps == 1.5  # the gait's speed is kept
    base = resample_to(read_recording(walk_file), 100.0)[1000 : 1000 + sim.time_s.size]
    np.testing.assert_allclose(recs[0].acceleration_mps2 - sim.pedestrian_acceleration_mps2[0],
                               base, atol=1e-12)
    # the real gait motion dwarfs what the bridge adds (why single crossings are hard)
    assert np.std(base) > 10 * np.std(sim.pedestrian_acceleration_mps2[0])


def test_baseline_too_short_is_a_clear_error(walk_file):
    sc = Scenario.from_dict({"pedestrians": [{"activity": "walking", "gait": "slow"}]})
    sim, _, _ = simulate_with_baseline(sc, walk_file, offset_s=0.0)
    from pedsense.errors import InputError
    with pytest.raises(InputError, match="need 30.0 s from offset 180"):
        add_baseline(sim.recording(0), read_recording(walk_file), offset_s=180.0)


def test_cli_gait_baseline_roundtrip(run_cli, tmp_path, walk_file):
    scen = tmp_path / "walk.toml"
    scen.write_text('[[pedestrians]]\nactivity = "walking"\ngait = "normal"\n')
    out = tmp_path / "real.csv"
    r = run_cli("simulate", scen, "--out", out, "--gait-baseline", walk_file,
                "--baseline-offset-s", "10")
    assert r.code == 0, r.err
    side = json.loads(out.with_suffix(".json").read_text())
    assert side["gait_baseline"]["offset_s"] == 10.0
    rec = read_pedsense_csv(out)[0]
    assert np.std(rec.acceleration_mps2) > 1.0  # real walking: ~2 m/s^2 RMS
