"""Where a stored recording's start time came from: its own clock, or (silently, before) the
file's modification time (zip members' own times: test_zip_member_times.py). Tracking by day or week depends on it, so ingest says it, the store
keeps it (``metadata["start_time_source"]``) and `bridge status` counts it."""

from __future__ import annotations

import json
import os
import zipfile
from datetime import UTC, datetime

from pedsense.store import Store

from .conftest import T0, write_variants

MTIME = datetime(2026, 5, 4, 12, 0, tzinfo=UTC)


def _folder(tmp_path, base_crowd):
    """Three crossings; the third without its sidecar (no clock) and a known mtime."""
    recs = tmp_path / "recs"
    paths = write_variants(recs, base_crowd, 3)
    paths[2].with_suffix(".json").unlink()
    os.utime(paths[2], (MTIME.timestamp(), MTIME.timestamp()))
    return recs, paths


def test_ingest_says_when_the_start_time_is_the_files_modification_time(tmp_path, run_cli, db,
                                                                         base_crowd):
    recs, paths = _folder(tmp_path, base_crowd)
    res = run_cli("ingest", recs, "--bridge", "B", "--db", db, "--quick")
    assert res.code == 0, res.err
    text = " ".join(res.out.split())
    assert (f"{paths[2]}: start time {MTIME.isoformat()} is the file's modification time "
            "(the recording has no clock of its own)") in text, res.out
    assert f"{paths[0]}: start time" not in text and f"{paths[1]}: start time" not in text
    assert "note: 1 of the 3 stored recording(s) have no clock of their own" in text
    with Store(db) as store:
        stored = {r.source_name: r for r in store.recordings("B")}
    assert stored["rec-0002.csv"].metadata["start_time_source"] == "file modification time"
    assert stored["rec-0002.csv"].start_time == MTIME
    assert stored["rec-0000.csv"].metadata["start_time_source"] == "recording"
    assert stored["rec-0000.csv"].start_time == T0
    # quiet: the per-file line goes, the count stays; a re-ingest stores nothing, says nothing
    res = run_cli("ingest", recs, "--bridge", "B", "--db", db, "--quick", "-q")
    assert res.code == 0 and "start time" not in res.out and "no clock" not in res.out


def test_bridge_status_counts_start_times_from_file_modification_times(tmp_path, run_cli, db,
                                                                       base_crowd):
    recs, _ = _folder(tmp_path, base_crowd)
    assert run_cli("ingest", recs, "--bridge", "B", "--db", db, "--quick", "-q").code == 0
    res = run_cli("bridge", "status", "B", "--db", db)
    assert res.code == 0, res.err
    text = " ".join(res.out.split())
    assert ("start times: 1 of 3 recording(s) have no clock of their own; their start times "
            "are file modification times") in text, res.out
    st = json.loads(run_cli("bridge", "status", "B", "--db", db, "--json").out)
    assert st["start_times_from_file_mtime"] == 1
    assert st["start_time_sources"] == {"file modification time": 1, "recording": 2}
    assert st["recordings"] == 3 and "modes" in st and "windows" in st  # the old fields stay


def test_bridge_status_says_nothing_when_every_recording_has_a_clock(tmp_path, run_cli, db,
                                                                     base_crowd):
    write_variants(tmp_path / "recs", base_crowd, 2)
    assert run_cli("ingest", tmp_path / "recs", "--bridge", "B", "--db", db, "--quick",
                   "-q").code == 0
    res = run_cli("bridge", "status", "B", "--db", db)
    assert res.code == 0 and "start times" not in res.out
    st = json.loads(run_cli("bridge", "status", "B", "--db", db, "--json").out)
    assert st["start_times_from_file_mtime"] == 0
    assert st["start_time_sources"] == {"recording": 2}


def test_a_zip_member_without_a_clock_or_a_time_of_its_own_takes_the_archives_mtime(
        tmp_path, run_cli, db, base_crowd):
    """A member with a time of its own takes that (tests/crowd/test_zip_member_times.py);
    one whose DOS time is 1980-01-01 00:00, zip's "no time", falls back to the archive's."""
    recs, paths = _folder(tmp_path, base_crowd)
    z = tmp_path / "batch.zip"
    no_time = (1980, 1, 1, 0, 0, 0)
    with zipfile.ZipFile(z, "w") as zf:
        zf.writestr(zipfile.ZipInfo("walk.csv", no_time), paths[2].read_bytes())
        zf.writestr(zipfile.ZipInfo("clocked.csv", no_time), paths[0].read_bytes())
        zf.writestr(zipfile.ZipInfo("clocked.json", no_time),
                    paths[0].with_suffix(".json").read_bytes())
    when = datetime(2026, 6, 1, 8, 30, tzinfo=UTC)
    os.utime(z, (when.timestamp(), when.timestamp()))
    res = run_cli("ingest", z, "--bridge", "B", "--db", db, "--quick")
    assert res.code == 0, res.err
    assert f"{z}/walk.csv: start time {when.isoformat()} is the file's modification time" in res.out
    assert "clocked.csv: start time" not in res.out
    st = json.loads(run_cli("bridge", "status", "B", "--db", db, "--json").out)
    assert st["start_times_from_file_mtime"] == 1
    assert st["start_time_sources"] == {"file modification time": 1, "recording": 1}


def test_bytes_with_no_clock_and_no_file_time_start_when_processed(tmp_path, base_crowd):
    """A RecordingTask built by hand from bytes (no mtime) and no clock in the file was stored
    at 1970-01-01, and day/week tracking then ran from 1970 to today."""
    from pedsense.crowd.pipeline import RecordingTask, process_recording
    from pedsense.crowd.start_times import FILE_TIME_SOURCES, INGEST_TIME_SOURCE

    (path,) = write_variants(tmp_path / "recs", base_crowd, 1)
    path.with_suffix(".json").unlink()  # the sidecar holds the clock
    before = datetime.now(UTC)
    r = process_recording(RecordingTask(path.name, data=path.read_bytes()))
    assert r.ok, r.error
    assert r.metadata["start_time_source"] == INGEST_TIME_SOURCE in FILE_TIME_SOURCES
    assert before <= datetime.fromisoformat(r.start_time) <= datetime.now(UTC)
