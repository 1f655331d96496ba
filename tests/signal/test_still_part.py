"""A standing record that starts and ends walking: identify analyses the still part.

Real data: Oxford step-counter DataSet (Oxford-step-counter/DataSet on GitHub), CC BY 4.0.
The walking before and after is a real rigid-ground walk (the phone in the hand); the still
part is a simulated standing pedestrian on the paper's bridge.
"""

from __future__ import annotations

import json

import numpy as np
import pytest

from pedsense.recordings import read_recording
from pedsense.recordings.recording import Recording
from pedsense.recordings.writers import write_phyphox_csv
from pedsense.signal import identify
from pedsense.simulate import Scenario, simulate

SCENARIO = {
    "bridge": {"length_m": 33.0, "flexural_rigidity_Nm2": 1.389e9, "mass_per_length_kgm": 224.0,
               "elements": 10, "damping_ratio": 0.005},
    "ambient": {"force_std_N": 1.0, "seed": 3},
    "simulation": {"sample_rate_hz": 100.0, "solver": "coupled", "duration_s": 30.0},
    "pedestrians": [{"activity": "standing", "mass_kg": 60.0, "position_m": 9.9}],
    "noise": {"level": 0.05, "seed": 4},
}
ON_S, OFF_S = 12.0, 8.0


@pytest.fixture(scope="module")
def mixed(recordings_dir):
    """(walk on 12 s + standing 30 s + walk off 8 s, the standing record, coupled f_b1)."""
    sim = simulate(Scenario.from_dict(SCENARIO))
    standing = sim.recording(0)
    walk = read_recording(recordings_dir / "oxford-step-counter" / "validation"
                          / "user1_hand_1506421989895.csv")
    fs = standing.sample_rate_hz
    assert abs(walk.sample_rate_hz - fs) < 0.1
    w = walk.acceleration_mps2
    a = np.concatenate([w[2000:2000 + int(ON_S * fs)], standing.acceleration_mps2,
                        w[6000:6000 + int(OFF_S * fs)]])
    rec = Recording(np.arange(a.size) / fs, a, fs, provenance={"source": "walk-stand-walk"})
    return rec, standing, float(sim.truth["coupled_frequencies_hz"][0])


def test_a_standing_record_is_analysed_where_the_phone_was_still(mixed):
    rec, standing, f1 = mixed
    r = identify(rec, activity="standing")
    assert r.bridge_frequencies_hz, r.notes
    # before: the gait's 1.88 Hz read as the bridge, "someone else walking on the span"
    assert abs(r.bridge_frequencies_hz[0] / f1 - 1) < 0.005, (r.bridge_frequencies_hz, f1)
    pure = identify(standing, activity="standing", use_metadata=False)
    assert abs(r.bridge_frequencies_hz[0] - pure.bridge_frequencies_hz[0]) < 0.5 * r.resolution_hz \
        + 2 * pure.modes[0].uncertainty_hz
    assert r.pacing_hz is None
    a, b = r.analysed_s
    assert ON_S < a <= ON_S + 2.0 and ON_S + 28.0 <= b < ON_S + 30.0
    assert any(n.startswith("analysed the still part") for n in r.notes), r.notes


def test_a_jumping_record_between_walks_is_analysed_where_the_phone_was_still(recordings_dir):
    """A jumper (three jumps from 2 s, then free vibration) between the same two real walks:
    the part without the walks gives the jumping record's own f_b1. On this light span the
    jumps shake the deck, and so the phone, by 0.6-0.7 m/s^2 RMS: the jumping record alone
    is analysed from its free vibration after them too (6-30 s), and so is the mixed one."""
    d = {**SCENARIO, "pedestrians": [{"activity": "jumping", "mass_kg": 70.0,
                                      "position_m": 16.5, "jump_start_s": 2.0,
                                      "jumps": 3}]}
    sim = simulate(Scenario.from_dict(d))
    jumping = sim.recording(0)
    walk = read_recording(recordings_dir / "oxford-step-counter" / "validation"
                          / "user1_hand_1506421989895.csv")
    fs = jumping.sample_rate_hz
    w = walk.acceleration_mps2
    a = np.concatenate([w[2000:2000 + int(ON_S * fs)], jumping.acceleration_mps2,
                        w[6000:6000 + int(OFF_S * fs)]])
    rec = Recording(np.arange(a.size) / fs, a, fs, provenance={"source": "walk-jump-walk"})
    pure = identify(jumping, activity="jumping", use_metadata=False)
    r = identify(rec, activity="jumping")
    assert pure.bridge_frequencies_hz and r.bridge_frequencies_hz, r.notes
    assert abs(r.bridge_frequencies_hz[0] - pure.bridge_frequencies_hz[0]) < 0.5 * r.resolution_hz \
        + 2 * pure.modes[0].uncertainty_hz, (r.bridge_frequencies_hz, pure.bridge_frequencies_hz)
    assert pure.analysed_s[0] == pytest.approx(6.0) and r.analysed_s[0] == pytest.approx(ON_S + 6.0)
    assert ON_S + 28.0 <= r.analysed_s[1] < ON_S + 30.0
    assert any("or the jumps themselves" in n for n in r.notes), r.notes
    assert abs(r.bridge_frequencies_hz[0] / float(sim.truth["coupled_frequencies_hz"][0]) - 1) \
        < 0.003


def test_a_blind_record_only_gets_a_note(mixed):
    rec, _, _ = mixed
    r = identify(rec)
    assert r.analysed_s[0] == 0.0 and r.analysed_s[1] > 49.0
    assert any("activity='standing' analyses that part alone" in n for n in r.notes), r.notes


def test_a_simulated_standing_record_is_untouched(mixed):
    _, standing, _ = mixed
    r = identify(standing, activity="standing", use_metadata=False)
    assert r.analysed_s == (standing.time_s[0], standing.time_s[-1])
    assert not any("still part" in n for n in r.notes)


def test_the_inspection_figure_shades_the_still_part(mixed):
    import matplotlib.pyplot as plt

    from pedsense.recordings.plotting import inspection_figure

    rec, _, _ = mixed
    fig = inspection_figure(rec)
    try:
        labels = [h.get_label() for h in fig.axes[0].get_legend().legend_handles]
        assert "longest still part 13.0–41.0 s" in labels, labels
    finally:
        plt.close(fig)


def test_cli_window_inspect_motion_and_bad_windows(mixed, run_cli, tmp_path):
    rec, _, f1 = mixed
    path = tmp_path / "walk_stand_walk.csv"
    write_phyphox_csv(path, rec, tilt_deg=10.0)
    r = run_cli("inspect", path)
    assert r.code == 0, r.err
    assert "motion:    moved for 20 s" in r.out and "still from 13.0 to 41.0 s" in r.out, r.out
    r = run_cli("identify", path, "--window", "14,40", "--json")
    assert r.code == 0, r.err
    d = json.loads(r.out)
    assert d["analysed_s"][0] >= 14.0 and d["analysed_s"][1] < 40.0
    assert abs(d["bridge_frequencies_hz"][0] / f1 - 1) < 0.005
    for bad, text in (("100,200", "holds 0 sample(s)"), ("20,10", "start before its end")):
        r = run_cli("identify", path, "--window", bad)
        assert r.code == 2 and text in r.err and r.err.strip().count("\n") == 0, r.err
    r = run_cli("inspect", path, "--window", "20", "30", "--json")
    assert r.code == 0, r.err
    rep = json.loads(r.out)
    assert rep["duration_s"] == pytest.approx(10.0) and rep["motion"]["moving_s"] == 0.0
