"""``inspect``'s motion line and JSON say what was measured, and its figure says where it stops.

Before: a simulated walker's record was called "still throughout" (its body model is not shaken
by its own steps), ``motion.still_rms_mps2`` was the fixed 0.5 threshold under a name that reads
like a measurement, and the spectrogram stopped at 50 Hz for a 405 Hz record and left its ends
blank without saying so.
"""

from __future__ import annotations

import json

import numpy as np
import pytest
from recfixtures import phyphox_table, walk

from pedsense.recordings import read_recording
from pedsense.recordings.motion import STILL_RMS_MPS2
from pedsense.recordings.pedsense_csv import write_pedsense_csv


def _simulated(tmp_path, activity: str, name: str = "sim.csv"):
    """A pedsense CSV like simulate's: 20 s of a small bridge vibration felt by the body."""
    t = np.arange(2000) / 100.0
    a = 0.05 * np.sin(2 * np.pi * 3.6 * t) * np.sin(np.pi * t / 20.0)
    side = {"bridge": {"length_m": 33.0},
            "pedestrians": [{"activity": activity, "pedestrian_mass_kg": 70.0}]}
    p = tmp_path / name
    write_pedsense_csv(p, t, [a], side)
    return p


@pytest.mark.parametrize("activity,actor", [("walking", "walker"), ("jumping", "jumper")])
def test_a_simulated_walker_is_not_said_to_stand_still(tmp_path, run_cli, activity, actor):
    p = _simulated(tmp_path, activity)
    res = run_cli("inspect", p)
    assert res.code == 0, res.err
    (line,) = [ln for ln in res.out.splitlines() if ln.startswith("motion:")]
    assert "still throughout" not in line
    assert "no movement detected (every 1 s RMS below 0.5 m/s^2" in line
    assert f"does not mean the {actor} stood still" in line
    mo = json.loads(run_cli("inspect", p, "--json").out)["motion"]
    assert mo["moving_s"] == 0.0
    assert f"simulated {actor}'s record" in mo["note"]


def test_a_simulated_standing_record_has_no_such_note(tmp_path, run_cli):
    p = _simulated(tmp_path, "standing")
    res = run_cli("inspect", p)
    assert "no movement detected" in res.out and "stood still" not in res.out
    assert json.loads(run_cli("inspect", p, "--json").out)["motion"]["note"] is None


def test_the_json_names_the_threshold_as_one(tmp_path, run_cli):
    """``moving_threshold_mps2`` is the fixed level; ``still_rms_mps2`` is kept as its old name;
    ``peak_rms_mps2`` is what the record measured."""
    w = walk(duration_s=20)
    p = tmp_path / "Raw Data.csv"
    p.write_text(phyphox_table(w.time_s, w.total_mps2))
    mo = json.loads(run_cli("inspect", p, "--json").out)["motion"]
    assert mo["moving_threshold_mps2"] == STILL_RMS_MPS2 == 0.5
    assert mo["still_rms_mps2"] == mo["moving_threshold_mps2"]
    assert mo["peak_rms_mps2"] != pytest.approx(STILL_RMS_MPS2)
    assert mo["note"] is None  # a phone's record: no simulated-body note
    assert set(mo) == {"moving_s", "still_s", "peak_rms_mps2", "moving_threshold_mps2",
                       "still_rms_mps2", "note"}


def _figure(rec):
    from pedsense.recordings.plotting import inspection_figure

    return inspection_figure(rec)


def _walk_figure(tmp_path, duration_s: float):
    """A phyphox walk of ``duration_s``, read back, and its inspection figure's spectrogram."""
    w = walk(duration_s=duration_s)
    p = tmp_path / "Raw Data.csv"
    p.write_text(phyphox_table(w.time_s, w.total_mps2))
    rec = read_recording(p)
    fig = _figure(rec)
    return rec, fig, fig.axes[1]


def test_the_plot_says_where_its_frequency_axes_stop(tmp_path):
    import matplotlib.pyplot as plt

    w = walk(duration_s=20, rate_hz=400.0)
    p = tmp_path / "fast.csv"
    p.write_text(phyphox_table(w.time_s, w.total_mps2))
    fig = _figure(read_recording(p))
    try:
        spec, welch = fig.axes[1], fig.axes[2]  # (axes[3] is the colour bar)
        assert spec.get_ylim()[1] == pytest.approx(50.0)
        assert welch.get_xlim()[1] == pytest.approx(50.0)
        for ax in (spec, welch):
            assert "0–50 Hz shown (cut there; the record is trusted up to 200 Hz)" \
                in ax.get_title(), ax.get_title()
    finally:
        plt.close(fig)
    slow = tmp_path / "slow.csv"
    w = walk(duration_s=20, rate_hz=50.0)
    slow.write_text(phyphox_table(w.time_s, w.total_mps2))
    fig = _figure(read_recording(slow))
    try:
        assert fig.axes[1].get_ylim()[1] == pytest.approx(25.0)
        assert "0–25 Hz (the Nyquist frequency)" in fig.axes[1].get_title()
    finally:
        plt.close(fig)


def test_the_plot_marks_the_spectrogram_ends_it_cannot_fill(tmp_path):
    """8 s segments every 2 s, drawn at their centres ±1 s: the first and last 3 s have no column."""
    import matplotlib.pyplot as plt

    rec, fig, spec = _walk_figure(tmp_path, 20)
    try:
        assert "the first and last 3 s (hatched) have none" in spec.get_title()
        (mesh,) = spec.collections
        x = mesh.get_coordinates()[0, :, 0]
        t0, t1 = rec.time_s[0], rec.time_s[-1] + 1 / rec.sample_rate_hz
        assert x[0] == pytest.approx(t0 + 3.0) and x[-1] == pytest.approx(t1 - 3.0)
        assert spec.get_xlim() == pytest.approx((t0, t1))
        hatched = [pt for pt in spec.patches if pt.get_hatch()]
        assert len(hatched) == 2
        labels = [h.get_label() for h in spec.get_legend().legend_handles]
        assert labels == ["no segment centred here"]
    finally:
        plt.close(fig)


def test_the_plot_labels_a_simulated_walkers_span_as_no_movement(tmp_path):
    import matplotlib.pyplot as plt

    fig = _figure(read_recording(_simulated(tmp_path, "walking")))
    try:
        labels = [h.get_label() for h in fig.axes[0].get_legend().legend_handles]
        assert "no movement 0.0–20.0 s (simulated: no gait motion)" in labels, labels
        assert not any(lb.startswith("longest still part") for lb in labels)
    finally:
        plt.close(fig)


def test_the_plot_says_when_only_the_end_is_blank(tmp_path):
    """9 s: one 8 s segment, drawn over its samples; the last 1 s is in no segment."""
    import matplotlib.pyplot as plt

    rec, fig, spec = _walk_figure(tmp_path, 9)
    try:
        assert "one 8 s segment, drawn over its samples, so the last 1 s (hatched) has none" \
            in spec.get_title(), spec.get_title()
        x = spec.collections[0].get_coordinates()[0, :, 0]
        assert x[0] == pytest.approx(rec.time_s[0]) and x[-1] == pytest.approx(rec.time_s[0] + 8)
        assert len([pt for pt in spec.patches if pt.get_hatch()]) == 1
    finally:
        plt.close(fig)
