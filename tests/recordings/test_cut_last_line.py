"""A file cut off while it was written: its last line has no line ending and is not used.

``head -c 20000 walk.csv`` ends in the middle of a row: ``7.830000,1.908025`` of
``7.830000,1.908025909e-02``, a value 100 times too large that looks like any other. A
last line without a line ending is dropped and the Recording's ``metadata["notes"]``
says so; ``inspect`` and ``identify`` print the note. A last line that cannot be the
start of a row (more fields than the row above) is an error. A sidecar that states a
duration far from the record's length gets a note too.
"""

from __future__ import annotations

import json
import zipfile
from pathlib import Path

import numpy as np
import pytest
from recfixtures import generic_csv, phyphox_zip, sensor_logger_files, walk, write_folder

from pedsense.errors import RecordingError
from pedsense.recordings import read_recording
from pedsense.recordings.pedsense_csv import write_pedsense_csv

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


def _notes(rec) -> list[str]:
    return list(rec.metadata.get("notes", []))


def _cut_note(rec, text: str) -> str:
    hits = [n for n in _notes(rec) if "no line ending" in n]
    assert len(hits) == 1, _notes(rec)
    assert repr(text[:40]) in hits[0], hits[0]  # the note quotes up to 40 characters
    return hits[0]


def _cut(path: Path, out: Path, n_bytes: int, sidecar: bool = True) -> Path:
    out.write_bytes(path.read_bytes()[:n_bytes])
    if sidecar and path.with_suffix(".json").exists():
        out.with_suffix(".json").write_bytes(path.with_suffix(".json").read_bytes())
    return out


def _pedsense_walk(tmp_path: Path, duration_s: float = 22.0, side: dict | None = None) -> Path:
    t = np.arange(int(round(duration_s * 100))) / 100.0
    rng = np.random.default_rng(3)
    a = 0.02 * np.sin(2 * np.pi * 3.6 * t) + 0.002 * rng.standard_normal(t.size)
    p = tmp_path / "walk.csv"
    write_pedsense_csv(p, t, [a], side)
    return p


# ------------------------------------------------------------------ pedsense CSV


def test_simulated_walk_cut_mid_number_the_newcomers_case(tmp_path, run_cli):
    """The review's reproduction: simulate, ``head -c 20000``, identify."""
    walk_csv = tmp_path / "walk.csv"
    assert run_cli("simulate", EXAMPLES / "paper-walking.toml", "--out", walk_csv).code == 0
    full = read_recording(walk_csv)
    assert not _notes(full)
    cut = _cut(walk_csv, tmp_path / "w5.csv", 20000)
    last = cut.read_text().splitlines()[-1]
    assert not cut.read_text().endswith("\n") and len(last.split(",")[1]) < 15  # mid-number
    rec = read_recording(cut)
    _cut_note(rec, last)
    # every sample used is one of the whole file's, unchanged
    n = rec.n_samples
    assert n == len(cut.read_text().splitlines()) - 2  # header and the cut line
    np.testing.assert_array_equal(rec.acceleration_mps2, full.acceleration_mps2[:n])
    # the sidecar says 22 s of simulation, the file holds 7.8 s
    (dur,) = [x for x in _notes(rec) if "sidecar" in x]
    assert "w5.json" in dur and "21.99 s" in dur and "7.83 s" in dur, dur

    res = run_cli("identify", cut)
    assert res.code == 0, res.err
    text = " ".join(res.out.split())  # rich wraps long lines
    assert "note: the last line of w5.csv has no line ending" in text, res.out
    assert "note: the sidecar w5.json says the record lasts 21.99 s" in text, res.out
    res = run_cli("identify", cut, "--json")
    notes = json.loads(res.out)["notes"]
    assert "no line ending" in notes[0] and "sidecar" in notes[1], notes
    res = run_cli("inspect", cut)
    assert res.code == 0 and "note:      the last line of w5.csv" in res.out, res.out
    rep = json.loads(run_cli("inspect", cut, "--json").out)
    assert rep["notes"] == _notes(rec)
    assert json.loads(run_cli("inspect", walk_csv, "--json").out)["notes"] == []


def test_pedsense_csv_last_line_without_ending_is_dropped_even_when_it_looks_whole(tmp_path):
    p = _pedsense_walk(tmp_path, 10.0)
    text = p.read_text()
    q = tmp_path / "noeol.csv"
    q.write_text(text.rstrip("\n"))
    rec = read_recording(q)
    assert rec.n_samples == 999
    _cut_note(rec, text.splitlines()[-1])
    assert rec.metadata["column"] == "pedestrian_1_acceleration_mps2"


def test_pedsense_csv_cut_within_the_time_column(tmp_path):
    p = _pedsense_walk(tmp_path, 10.0)
    text = p.read_text()
    q = tmp_path / "short.csv"
    q.write_text(text + "10.00")  # a row begun, cut before its first comma
    rec = read_recording(q)
    assert rec.n_samples == 1000
    _cut_note(rec, "10.00")


def test_pedsense_csv_last_line_with_extra_fields_is_an_error(tmp_path, run_cli):
    from clihelpers import one_line_error

    p = _pedsense_walk(tmp_path, 10.0)
    q = tmp_path / "junk.csv"
    q.write_text(p.read_text() + "10.0,1.0,2.0,3.0")
    with pytest.raises(RecordingError, match=r"junk\.csv: the last line has no line ending and 4 "
                                             r"fields where the row above has 2"):
        read_recording(q)
    one_line_error(run_cli("inspect", q), "junk.csv", "no line ending")


def test_sidecar_duration_that_fits_gives_no_note(tmp_path):
    side = {"scenario": {"simulation": {"duration_s": 10.0}}}
    assert not _notes(read_recording(_pedsense_walk(tmp_path, 10.0, side)))
    side = {"solver": {"steps": 19980, "time_step_s": 0.0005}}  # what simulate writes
    assert not _notes(read_recording(_pedsense_walk(tmp_path, 10.0, side)))


def test_sidecar_duration_far_from_the_record_is_a_note_not_an_error(tmp_path):
    side = {"scenario": {"simulation": {"duration_s": 60.0}}}
    rec = read_recording(_pedsense_walk(tmp_path, 10.0, side))
    (note,) = _notes(rec)
    assert "60 s" in note and "10 s" in note and "walk.json" in note, note


@pytest.mark.parametrize("side, says", [
    ({"scenario": {"simulation": {"duration_s": -5}}}, "scenario.simulation.duration_s"),
    ({"scenario": {"simulation": {"duration_s": "long"}}}, "scenario.simulation.duration_s"),
    ({"scenario": {"simulation": 3}}, "scenario.simulation"),
    ({"solver": {"steps": 1.5, "time_step_s": 0.001}}, "solver.steps"),
    ({"solver": {"steps": 100, "time_step_s": 0}}, "solver.time_step_s"),
    ({"solver": []}, "solver"),
])
def test_sidecar_duration_of_the_wrong_kind_is_an_error(tmp_path, side, says):
    with pytest.raises(RecordingError, match=rf"walk\.json: sidecar '?{says}'? must be"):
        read_recording(_pedsense_walk(tmp_path, 10.0, side))


# ------------------------------------------------------------------ other formats


def test_generic_csv_cut_mid_number(tmp_path, run_cli):
    w = walk(duration_s=10)
    text = generic_csv(w)
    whole = tmp_path / "acc.csv"
    whole.write_text(text)
    lines = text.splitlines()
    cut_at = len(text) - len(lines[-1]) - 1 - 4  # four characters short of the second-last row
    q = _cut(whole, tmp_path / "cut.csv", cut_at, sidecar=False)
    last = q.read_text().splitlines()[-1]
    rec = read_recording(q)
    _cut_note(rec, last)
    assert rec.n_samples == len(lines) - 3  # header, the cut row, the row never written
    assert "note:      the last line of cut.csv has no line ending" in run_cli("inspect", q).out
    assert not _notes(read_recording(whole))


def test_generic_csv_short_last_line_is_said_too(tmp_path):
    """``7.83,`` (a row cut after its first field) was dropped before, but silently."""
    w = walk(duration_s=10)
    p = tmp_path / "acc.csv"
    p.write_text(generic_csv(w) + "10.0,")
    _cut_note(read_recording(p), "10.0,")


def test_generic_csv_with_integer_clock_keeps_nanoseconds(tmp_path):
    """Dropping the cut line before parsing keeps an int64 nanosecond clock exact."""
    w = walk(duration_s=10)
    text = generic_csv(w, "ns", header=False)
    p = tmp_path / "ns.csv"
    p.write_text(text + "1600000010000000000,0.1")
    rec = read_recording(p)
    _cut_note(rec, "1600000010000000000,0.1")
    assert rec.metadata["start_time_utc"].startswith("2020-09-13T12:26:40")
    assert np.allclose(np.diff(rec.time_s), 0.01, atol=1e-9)


def test_generic_csv_in_a_zip_cut_off(tmp_path):
    w = walk(duration_s=10)
    text = generic_csv(w)
    z = tmp_path / "one.zip"
    with zipfile.ZipFile(z, "w") as zf:
        zf.writestr("acc.csv", text[:-30])
    rec = read_recording(z)
    note = _cut_note(rec, text[:-30].splitlines()[-1])
    assert "acc.csv" in note


def test_generic_csv_last_line_with_extra_fields_is_an_error(tmp_path):
    w = walk(duration_s=10)
    p = tmp_path / "acc.csv"
    p.write_text(generic_csv(w) + "10.0,1,2,3,4,5")
    with pytest.raises(RecordingError, match=r"acc\.csv: the last line has no line ending"):
        read_recording(p)


def test_header_only_file_without_line_ending_is_not_a_cut_row(tmp_path):
    p = tmp_path / "head.csv"
    p.write_text("# from a logger\ntime (s),az")
    with pytest.raises(RecordingError, match="no data rows") as err:
        read_recording(p)
    assert "line ending" not in str(err.value)


def test_phyphox_zip_with_cut_data_member(tmp_path):
    w = walk(duration_s=10)
    z = phyphox_zip(tmp_path / "good.zip", w)
    cut = tmp_path / "cut.zip"
    with zipfile.ZipFile(z) as src, zipfile.ZipFile(cut, "w") as dst:
        for info in src.infolist():
            data = src.read(info)
            if info.filename == "Raw Data.csv":
                data = data[:-7]
                last = data.decode().splitlines()[-1]
            dst.writestr(info, data)
    assert not _notes(read_recording(z))
    rec = read_recording(cut)
    assert "Raw Data.csv" in _cut_note(rec, last)
    assert rec.n_samples == read_recording(z).n_samples - 1


def test_sensor_logger_folder_with_cut_accelerometer(tmp_path):
    w = walk(duration_s=10)
    files = sensor_logger_files(w)
    files["TotalAcceleration.csv"] = files["TotalAcceleration.csv"][:-5]
    d = write_folder(tmp_path / "export", files)
    rec = read_recording(d)
    note = _cut_note(rec, files["TotalAcceleration.csv"].splitlines()[-1])
    assert "TotalAcceleration.csv" in note


def test_ingest_says_and_stores_what_the_reader_noted(tmp_path, run_cli, db):
    """`pedsense ingest` of a cut-off file prints the reader's note and keeps it with the
    stored recording (``metadata["reader_notes"]``); a whole file has none."""
    from pedsense.store import Store

    whole = _pedsense_walk(tmp_path)
    cut = _cut(whole, tmp_path / "cut.csv", 20000)
    res = run_cli("ingest", whole, cut, "--bridge", "B", "--db", db, "--quick")
    assert res.code == 0, res.err
    text = " ".join(res.out.split())
    assert "cut.csv: note: the last line of cut.csv has no line ending" in text, res.out
    assert "walk.csv: note" not in text
    with Store(db) as store:
        stored = {r.source_name: r for r in store.recordings("B")}
    assert "no line ending" in stored["cut.csv"].metadata["reader_notes"][0]
    assert "reader_notes" not in stored["walk.csv"].metadata
