"""Pacing rate found by pedsense on real walking recordings vs the ground-truth cadence (3 %).

Data: Oxford step-counter DataSet (Oxford-step-counter/DataSet on GitHub), CC BY 4.0.

Ground truth: in the validation files, the instants where the ground-truth step
count increases give the step intervals; the cadence is 1 / their robust mean
while walking (see pedsense.recordings.ground_truth). The optimisation folders
carry foot-switch states instead; each foot's contact onsets give strides.

The estimator under test is ``pedsense.signal.estimate_pacing_hz(recording)``
(float Hz or None), built separately; this test fails until it exists.
"""

from __future__ import annotations

import pytest

from pedsense.recordings import read_recording
from pedsense.recordings.ground_truth import (
    cadence_hz,
    oxford_stepcounter_strides,
    oxford_validation_step_times,
)

OXFORD = "oxford-step-counter"
CASES = [
    ("validation/user1_hand_1506421989895.csv", None),
    ("validation/user2_frontpocket_1506422217391.csv", None),
    ("optimisation/Pixel_Jamie_Hard_InHand_1/accelerometer.csv", "stepcounter"),
    pytest.param(
        "optimisation/Samsung_Carmelo_Hard_FrontPocket_1/accelerometer.csv",
        "stepcounter",
        # in a front pocket the thigh swing puts the stride rate (0.80 Hz) and its odd
        # multiples (2.4 Hz) in the record and 3.2 / 4.8 Hz are weak: found by the stride comb
    ),
]


def _truth(recordings_dir, name: str, kind: str | None) -> float:
    base = recordings_dir / OXFORD
    if kind is None:
        return cadence_hz(oxford_validation_step_times(base / name))
    right, left = oxford_stepcounter_strides((base / name).parent / "stepcounter.csv")
    return 0.5 * (cadence_hz(right, 2) + cadence_hz(left, 2))


@pytest.mark.parametrize(
    "name,kind",
    CASES,
    ids=["user1_hand", "user2_frontpocket", "pixel_inhand", "samsung_frontpocket"],
)
def test_pacing_matches_ground_truth_cadence(recordings_dir, name, kind):
    from pedsense.signal import estimate_pacing_hz

    rec = read_recording(recordings_dir / OXFORD / name)
    truth = _truth(recordings_dir, name, kind)
    found = estimate_pacing_hz(rec)
    assert found is not None, f"no pacing rate found in {name} (truth {truth:.3f} Hz)"
    assert found == pytest.approx(truth, rel=0.03), (
        f"{name}: found {found:.3f} Hz, truth {truth:.3f} Hz"
    )


@pytest.mark.parametrize(
    "name,bridge_allowed",
    [("validation/user1_hand_1506421989895.csv", 0),
     ("validation/user2_frontpocket_1506422217391.csv", 0),
     ("optimisation/Pixel_Jamie_Hard_InHand_1/accelerometer.csv", 0),
     ("optimisation/Samsung_Carmelo_Hard_FrontPocket_1/accelerometer.csv", 0)],
    ids=["user1_hand", "user2_frontpocket", "pixel_inhand", "samsung_frontpocket"],
)
def test_rigid_ground_walks_report_no_bridge(recordings_dir, name, bridge_allowed):
    """These walks are on rigid ground: every "bridge" peak would be a false alarm.

    A real cadence wanders over a 3-minute walk, so line k of the gait spreads k
    times as far as the fundamental; the blank widens with the order (pacing.
    cadence_wander_hz). Before that, user2 reported 7.93 and 12.22 Hz (4.5 and
    6.9 f_p) and Samsung 1.44 and 5.64 Hz; Samsung keeps a 13.2 dB peak 9 % below
    f_p (the threshold there is 13.1 dB), which no per-order blank reaches.
    """
    from pedsense.signal import identify

    rec = read_recording(recordings_dir / OXFORD / name)
    ident = identify(rec)
    truth = _truth(recordings_dir, name, None if name.startswith("validation/") else "stepcounter")
    assert ident.pacing_hz == pytest.approx(truth, rel=0.03), (ident.pacing_hz, truth)
    assert any("cadence wanders" in n for n in ident.notes)
    assert len(ident.bridge_frequencies_hz) <= bridge_allowed, ident.bridge_frequencies_hz
    # a correct hint must not make it worse: told "walking", the Samsung front-pocket walk
    # once took the ordinary comb, skipped the stride lines and reported 2.38, 2.40 and
    # 5.66 Hz (1.5 and 3.5 f_p, off the ideal comb by the wandering cadence)
    hinted = identify(rec, activity="walking")
    assert len(hinted.bridge_frequencies_hz) <= bridge_allowed, hinted.bridge_frequencies_hz
    # the body's own gait, recognised whatever the record's length: over 3 minutes the
    # wandering cadence spreads the Samsung and Pixel walks' pacing line below 1.5 m/s2
    # (no note before), their RMS (1.7-2.4 m/s2) stays
    assert any("the walker's own gait motion" in n for n in hinted.notes), hinted.notes


@pytest.mark.parametrize("activity", ["standing", "deck"])
@pytest.mark.parametrize("name", [
    "optimisation/Samsung_Carmelo_Hard_FrontPocket_1/accelerometer.csv",
    "validation/user2_frontpocket_1506422217391.csv",
])
def test_a_walk_declared_standing_or_deck_reports_no_gait_line_as_a_mode(recordings_dir, name,
                                                                        activity):
    """Two front-pocket walks told `standing` / `deck`. Before, the gait's lines came out as
    bridge modes with p < 0.0001: 1.58, 2.38, 2.40, 3.23 and 5.64 Hz on the Samsung record,
    whose comb only the stride search finds, and 1.5, 2.5, 3.5 and 4.5 f_p on user2's. Now
    no identified frequency lies on the comb (k f_p / 2, within the blank), and a note says
    the phone itself was walking."""
    from pedsense.signal import identify

    rec = read_recording(recordings_dir / OXFORD / name)
    r = identify(rec, activity=activity)
    # the comb the check below leans on is the walk's own (ground-truth cadence, 3 %)
    truth = _truth(recordings_dir, name, None if name.startswith("validation/") else "stepcounter")
    assert r.pacing_hz == pytest.approx(truth, rel=0.03), (r.pacing_hz, truth)
    half = max(0.12, 2.5 * r.resolution_hz)
    for f in r.bridge_frequencies_hz:
        k = round(2 * f / r.pacing_hz)
        assert abs(f - k * r.pacing_hz / 2) > half, (f, r.pacing_hz)
    assert any("phone itself was" in n and "walking" in n for n in r.notes), r.notes
