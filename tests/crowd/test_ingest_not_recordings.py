"""pedsense ingest FOLDER: files beside the recordings that are plainly no recording (notes, a
step counter's log) are skipped with a line saying why; a broken recording still fails.

Real files: Oxford step-counter DataSet (Oxford-step-counter/DataSet on GitHub), CC BY 4.0
(https://creativecommons.org/licenses/by/4.0/), read unchanged from ../shared/recordings
(or copied unchanged into a temporary folder).
"""

from __future__ import annotations

import json
import shutil
import zipfile

import pytest

from clihelpers import one_line_error

from .conftest import write_variants

SAMSUNG = "oxford-step-counter/optimisation/Samsung_Carmelo_Hard_FrontPocket_1"


def _stored(run_cli, db) -> int:
    return json.loads(run_cli("bridge", "list", "--db", db, "--json").out)[0]["recordings"]


def _folder(tmp_path, base_crowd, recordings_dir):
    """Two simulated crossings plus the shared folder's notes.txt and stepcounter.csv."""
    recs = tmp_path / "recs"
    write_variants(recs, base_crowd, 2)
    for name in ("notes.txt", "stepcounter.csv"):
        shutil.copy(recordings_dir / SAMSUNG / name, recs / name)
    return recs


def test_ingest_folder_skips_notes_and_step_counter_log(tmp_path, run_cli, db, base_crowd,
                                                        recordings_dir):
    recs = _folder(tmp_path, base_crowd, recordings_dir)
    res = run_cli("ingest", recs, "--bridge", "B", "--db", db, "--quick")
    assert res.code == 0, res.err
    assert res.err.strip() == ""
    lines = {ln.split(": not a recording, skipped: ")[0]: ln.split(": skipped: ")[-1]
             for ln in res.out.splitlines() if ": not a recording, skipped: " in ln}
    assert set(lines) == {str(recs / "notes.txt"), str(recs / "stepcounter.csv")}, res.out
    assert "no table of numbers" in lines[str(recs / "notes.txt")]
    assert "step counter" in lines[str(recs / "stepcounter.csv")]
    assert "2 stored, 0 already ingested, 0 failed, 2 skipped (not recordings)" in res.out
    assert _stored(run_cli, db) == 2
    # quiet: no per-file lines, the summary still counts them
    res = run_cli("ingest", recs, "--bridge", "B", "--db", db, "--quick", "-q")
    assert res.code == 0 and "not a recording" not in res.out
    assert "0 stored, 2 already ingested, 0 failed, 2 skipped (not recordings)" in res.out


def test_ingest_the_shared_recordings_folder(run_cli, db, recordings_dir):
    """The newcomer's case: the real shared folder, four walks beside notes and step logs."""
    res = run_cli("ingest", recordings_dir, "--bridge", "B", "--db", db, "--quick")
    assert res.code == 0, res.err
    assert "4 stored, 0 already ingested, 0 failed, 3 skipped (not recordings)" in res.out
    assert res.out.count(": not a recording, skipped: ") == 3


def test_a_file_named_on_the_command_line_is_still_read(tmp_path, run_cli, db, base_crowd,
                                                       recordings_dir):
    recs = _folder(tmp_path, base_crowd, recordings_dir)
    one_line_error(run_cli("ingest", recs / "notes.txt", "--bridge", "B", "--db", db),
                   "notes.txt: no data rows")
    one_line_error(run_cli("ingest", recs / "rec-0000.csv", recs / "stepcounter.csv",
                           "--bridge", "B", "--db", db, "--quick"),
                   "stepcounter.csv: cannot tell which column is the acceleration",
                   "nothing stored")
    assert _stored(run_cli, db) == 0


def test_only_non_recordings_in_the_folder_is_an_error(tmp_path, run_cli, db, recordings_dir):
    notes = tmp_path / "notes"
    notes.mkdir()
    shutil.copy(recordings_dir / SAMSUNG / "notes.txt", notes / "notes.txt")
    one_line_error(run_cli("ingest", notes, "--bridge", "B", "--db", db),
                   "no recordings found in", "notes.txt is not a recording", "no table of numbers")


@pytest.mark.parametrize("name, text, why", [
    ("cut.csv", "time,ax,ay,az\n", "no data rows"),  # only the header: cut off
    ("nan.csv", "time (s),ax,ay,az\n" + "".join(f"{i / 100},nan,nan,nan\n" for i in range(900)),
     "NaN"),
    ("back.csv", "time (s),az\n" + "".join(f"{(i % 300) / 100},{9.8 + 0.01 * (i % 7)}\n"
                                           for i in range(900)), "backwards"),
    ("junk.txt", "0.0,0.1,0.2,9.8\n0.01,0.1,abc,9.7\n", "which column"),  # damaged
])
def test_a_broken_recording_found_in_a_folder_still_fails(tmp_path, run_cli, db, base_crowd,
                                                          recordings_dir, name, text, why):
    recs = _folder(tmp_path, base_crowd, recordings_dir)
    (recs / name).write_text(text)
    res = run_cli("ingest", recs, "--bridge", "B", "--db", db, "--quick")
    one_line_error(res, name, why, "nothing stored")
    assert _stored(run_cli, db) == 0
    res = run_cli("ingest", recs, "--bridge", "B", "--db", db, "--quick", "--skip-bad")
    assert res.code == 0, res.err
    assert "2 stored, 0 already ingested, 1 failed, 2 skipped (not recordings)" in res.out
    assert f"skipped: {recs / name}: " in res.err


def test_zip_members_that_are_no_recordings_are_skipped(tmp_path, run_cli, db, base_crowd,
                                                        recordings_dir):
    recs = _folder(tmp_path, base_crowd, recordings_dir)
    z = tmp_path / "batch.zip"
    with zipfile.ZipFile(z, "w") as zf:
        for f in sorted(recs.iterdir()):
            zf.write(f, f"day1/{f.name}")
    res = run_cli("ingest", z, "--bridge", "B", "--db", db, "--quick")
    assert res.code == 0, res.err
    assert f"{z}/day1/notes.txt: not a recording, skipped: no table of numbers" in res.out
    assert f"{z}/day1/stepcounter.csv: not a recording, skipped: " in res.out
    assert "2 stored, 0 already ingested, 0 failed, 2 skipped (not recordings)" in res.out


def test_skipped_files_through_worker_processes(tmp_path, base_crowd, recordings_dir):
    """The same with local workers: the probe runs where the file is read."""
    from pedsense.crowd.pipeline import ingest_paths
    from pedsense.store import Store

    from .conftest import FAST

    recs = _folder(tmp_path, base_crowd, recordings_dir)
    with Store(f"sqlite:///{tmp_path / 'w.db'}", raw_dir=tmp_path / "raw", durable=False) as s:
        s.add_bridge("B", span_m=33.0)
        rep = ingest_paths(s, "B", [recs], workers=2, identify_options=FAST)
    assert rep.stored == 2 and not rep.failed
    assert sorted(o.name for o in rep.skipped) == [str(recs / "notes.txt"),
                                                   str(recs / "stepcounter.csv")]


def test_a_folder_of_unzipped_exports_is_one_recording_per_export(tmp_path, run_cli, db):
    """Two phyphox exports unzipped into subfolders of the folder given: each is one
    recording. They used to be walked file by file, so meta/device.csv and meta/time.csv
    were read alone (and failed the ingest)."""
    import sys
    from pathlib import Path

    sys.path.insert(0, str(Path(__file__).parents[1] / "recordings"))
    from recfixtures import phyphox_zip, walk

    top = tmp_path / "exports"
    for name, seed in (("walk-1", 0), ("walk-2", 1)):
        z = phyphox_zip(tmp_path / f"{name}.zip", walk(seed=seed))
        zipfile.ZipFile(z).extractall(top / "day" / name)
    res = run_cli("ingest", top, "--bridge", "B", "--db", db, "--quick")
    assert res.code == 0, res.err
    assert "2 stored, 0 already ingested, 0 failed" in res.out, res.out
    assert "device.csv" not in res.out and "time.csv" not in res.out
    assert _stored(run_cli, db) == 2


def test_the_sidecar_of_a_phyphox_format_simulation_is_skipped(tmp_path, run_cli, db):
    """`simulate --format phyphox` of two pedestrians writes r_pedestrian_1.csv,
    r_pedestrian_2.csv and r.json (no r.csv to pair it with): ingesting the folder stopped at
    r.json; named on the command line it is still refused, pointing at the CSVs."""
    from pathlib import Path

    example = Path(__file__).resolve().parents[2] / "examples" / "two-pedestrians.toml"
    out = tmp_path / "sim"
    assert run_cli("simulate", example, "--out", out / "r.csv", "--format", "phyphox").code == 0
    res = run_cli("ingest", out, "--bridge", "B", "--db", db, "--quick")
    assert res.code == 0, res.err
    assert ("r.json: not a recording, skipped: the JSON sidecar of a pedsense simulation"
            in res.out), res.out
    assert "2 stored, 0 already ingested, 0 failed, 1 skipped" in res.out
    assert _stored(run_cli, db) == 2
    one_line_error(run_cli("ingest", out / "r.json", "--bridge", "B", "--db", db),
                   "is the JSON sidecar of a pedsense simulation")
