"""``not_a_recording``: what `pedsense ingest` skips when it walks a folder, and what it never
skips (a broken recording must stay a failure).

Real files: Oxford step-counter DataSet (Oxford-step-counter/DataSet on GitHub), CC BY 4.0
(https://creativecommons.org/licenses/by/4.0/), read unchanged from ../shared/recordings.
"""

from __future__ import annotations

import pytest

from pedsense.recordings.probe import not_a_recording

OXFORD = "oxford-step-counter/optimisation"


@pytest.mark.parametrize("member, why", [
    ("Samsung_Carmelo_Hard_FrontPocket_1/notes.txt", "no table of numbers"),
    ("Samsung_Carmelo_Hard_FrontPocket_1/stepcounter.csv", "no acceleration column"),
    ("Pixel_Jamie_Hard_InHand_1/stepcounter.csv", "no acceleration column"),
])
def test_the_shared_folders_notes_and_step_counter_logs_are_no_recordings(recordings_dir,
                                                                         member, why):
    path = recordings_dir / OXFORD / member
    reason = not_a_recording(path)
    assert reason is not None and why in reason
    assert not_a_recording(path.read_bytes(), str(path)) == reason  # bytes (a zip member)


@pytest.mark.parametrize("name", [
    f"{OXFORD}/Samsung_Carmelo_Hard_FrontPocket_1/accelerometer.csv",
    f"{OXFORD}/Pixel_Jamie_Hard_InHand_1/accelerometer.csv",
    "oxford-step-counter/validation/user1_hand_1506421989895.csv",
    "oxford-step-counter/validation/user2_frontpocket_1506422217391.csv",
])
def test_real_recordings_may_be_recordings(recordings_dir, name):
    assert not_a_recording(recordings_dir / name) is None


@pytest.mark.parametrize("text", [
    "Recorded on the east footbridge.\nThe phone was in my left pocket.\n",
    "271 steps. the app went in background while in the pocket.",
    "# comment only\n\n",
])
def test_prose_is_no_recording(text):
    assert "no table of numbers" in not_a_recording(text.encode(), "notes.txt")


@pytest.mark.parametrize("text", [
    "timestamp,steps\n1000,0\n2000,1\n3000,1\n4000,2\n",    # a counter
    "t;event\n0;0\n1;1\n2;0\n",                             # 0/1 flags, ';'
    "583718802379394 1 0\n583718891990445 0 1\n",            # blank-separated
])
def test_whole_number_flags_and_counts_are_no_recording(text):
    assert "no acceleration column" in not_a_recording(text.encode(), "steps.csv")


@pytest.mark.parametrize("text", [
    "time,ax,ay,az\n",                                      # a header, no rows: cut off
    "time (s),acc_z (m/s^2)\n",
    "time_s,pedestrian_1_acceleration_mps2\n",
    "t,x,y,z\n0,1,0,0\n1,1,0,1\n",                           # whole numbers, but named axes
    "0.0,0.1,0.2,9.8\n0.01,0.1,0.2,9.",                      # cut off in a number
    "0.0,0.1,0.2,9.8\n",                                     # one row: too short
    "0.0,nan,nan,nan\n0.01,nan,nan,nan\n",                   # NaNs
    "0.02,0.1,0.2,9.8\n0.01,0.1,0.2,9.8\n0.0,0.1,0.2,9.7\n",  # time runs backwards
    "2024-01-01T10:00:00Z,,,\n2024-01-01T10:00:00.01Z,,,\n",  # an ISO clock, empty values
    "0,0,0,0\n1,0,0,0\n2,0,0,0\n",                           # whole zeros: a stuck sensor?
    "1,100,-3,16384\n2,101,-2,16380\n",                      # raw counts (not flags, not rising)
    "0,0;9,81\n0,01;9,79\n",                                 # decimal comma
    "time,ax,ay,az\n0.0,0.1,abc,9.8\n",                      # junk in a row
    "",                                                     # empty
    "\x00\x01binary\x00",                                   # binary
    '{"accelerometer": []}',                                # JSON: left to the reader
])
def test_a_broken_recording_is_never_called_no_recording(text):
    assert not_a_recording(text.encode(), "acc.csv") is None


def test_only_the_head_is_read(tmp_path):
    """A long step log with a decimal far beyond the sniffed head is still judged by its head."""
    from pedsense.recordings.tabular import HEAD_BYTES

    rows = "".join(f"{1000 + i},{i % 2}\n" for i in range(HEAD_BYTES // 6))
    p = tmp_path / "steps.csv"
    p.write_text(rows + "99999999,0.5\n")
    assert "no acceleration column" in not_a_recording(p)
    assert not_a_recording(tmp_path) is None  # a folder: an export, for the readers
    assert not_a_recording(tmp_path / "missing.csv") is None
