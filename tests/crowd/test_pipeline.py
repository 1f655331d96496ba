"""Per-recording work locally, in processes and on a real Dask LocalCluster: same results."""

from __future__ import annotations

import dataclasses
import json
import zipfile
from pathlib import Path

import pytest

from pedsense.crowd.pipeline import (
    expand_paths,
    ingest_paths,
    ingest_processed,
    process_recording,
    run_tasks,
)
from pedsense.errors import InputError
from pedsense.store import Store

from .conftest import FAST, write_variants


def comparable(r) -> dict:
    """A ProcessedRecording without where it ran (its path): for checking that backends agree."""
    d = dataclasses.asdict(r)
    del d["path"]
    d["metadata"] = json.dumps(d["metadata"], sort_keys=True)  # NaN == NaN once written out
    return d


def test_process_recording_reads_identifies_and_reports_errors(tmp_path, base_crowd):
    paths = write_variants(tmp_path / "recs", base_crowd, 3)
    tasks = expand_paths([tmp_path / "recs"], span_m=33.0, identify_options=FAST)
    assert [t.path for t in tasks] == [str(p) for p in paths]
    r = process_recording(tasks[0])
    assert r.ok and r.peaks and r.sample_rate_hz == pytest.approx(100.0)
    assert r.start_time.startswith("2026-03-02T07:00")
    assert r.metadata["start_time_source"] == "recording"
    assert r.activity in ("walking", "standing", "jumping")
    bad = tmp_path / "bad.csv"
    bad.write_text("this is not,a recording\nat,all\n")
    rb = process_recording(expand_paths([bad])[0])
    assert not rb.ok and "bad.csv" in rb.error and "\n" not in rb.error
    with pytest.raises(InputError, match=r"missing\.csv: no such file or folder"):
        expand_paths([tmp_path / "missing.csv"])


def test_zip_of_recordings_and_bytes_tasks_match_paths(tmp_path, base_crowd):
    paths = write_variants(tmp_path / "recs", base_crowd, 4)
    z = tmp_path / "batch.zip"
    with zipfile.ZipFile(z, "w") as zf:
        for p in paths:
            zf.write(p, f"day1/{p.name}")
            zf.write(p.with_suffix(".json"), f"day1/{p.with_suffix('.json').name}")
    ztasks = expand_paths([z], identify_options=FAST)
    assert len(ztasks) == 4 and all(t.data is not None for t in ztasks)
    ftasks = expand_paths(paths, identify_options=FAST)
    zr = [process_recording(t) for t in ztasks]
    fr = [process_recording(t.with_bytes()) for t in ftasks]
    assert [a.peaks for a in zr] == [b.peaks for b in fr]
    assert [a.start_time for a in zr] == [b.start_time for b in fr]


@pytest.mark.slow
def test_dask_local_cluster_matches_local_path(tmp_path, base_crowd, run_cli, monkeypatch):
    import distributed  # in the test extra: its absence fails, not skips
    n = 200
    write_variants(tmp_path / "recs", base_crowd, n)
    tasks = expand_paths([tmp_path / "recs"], span_m=33.0, identify_options=FAST)
    assert len(tasks) == n
    local = run_tasks(tasks, workers=2)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster:
        seen = []
        remote = run_tasks(tasks, scheduler=cluster.scheduler_address, progress=seen.append)
        # and through the command line
        db = f"sqlite:///{tmp_path / 'cli.db'}"
        monkeypatch.setenv("PEDSENSE_RAW_DIR", str(tmp_path / "raw-cli"))
        assert run_cli("bridge", "add", "C", "--span", "33", "--db", db).code == 0
        r = run_cli("ingest", *[t.path for t in tasks[:10]], "--bridge", "C", "--db", db,
                    "--scheduler", cluster.scheduler_address, "--quick", "--quiet")
        assert r.code == 0, r.err
        assert "10 stored" in r.out
    assert len(seen) == n
    # the store sees the same thing from both paths
    s1 = Store(f"sqlite:///{tmp_path / 'a.db'}", raw_dir=tmp_path / "raw-a", durable=False)
    s2 = Store(f"sqlite:///{tmp_path / 'b.db'}", raw_dir=tmp_path / "raw-b", durable=False)
    for s in (s1, s2):
        s.add_bridge("B", span_m=33.0)
    out1 = ingest_processed(s1, "B", local)
    out2 = ingest_processed(s2, "B", remote)
    assert sum(o.created for o in out1) == sum(o.created for o in out2) == n
    assert all(r.ok for r in local)
    assert [comparable(a) for a in local] == [comparable(b) for b in remote]
    f1, f2 = s1.peaks_frame("B"), s2.peaks_frame("B")
    for col in ("recording_id", "frequency_hz", "snr", "uncertainty_hz", "label", "start_time"):
        assert (f1[col] == f2[col]).all(), col
    assert [r.sha256 for r in s1.recordings("B")] == [r.sha256 for r in s2.recordings("B")]
    s1.close()
    s2.close()


def test_bad_file_stops_the_ingest_before_anything_is_stored(tmp_path, base_crowd):
    write_variants(tmp_path / "recs", base_crowd, 3)
    Path(tmp_path / "recs" / "zz-broken.csv").write_text("time_s,x\n0,1\n")
    with Store(f"sqlite:///{tmp_path / 'm.db'}", raw_dir=tmp_path / "raw", durable=False) as s:
        s.add_bridge("B", span_m=33.0)
        with pytest.raises(InputError, match=r"nothing stored \(skip_bad=True stores the rest\)$"):
            ingest_paths(s, "B", [tmp_path / "recs"], identify_options=FAST)
        assert s.recording_count("B") == 0
        rep = ingest_paths(s, "B", [tmp_path / "recs"], identify_options=FAST, skip_bad=True)
        assert rep.stored == 3 and len(rep.failed) == 1
        assert s.recording_count("B") == 3


def test_ingest_identifies_with_the_crowd_options_unless_overridden(tmp_path, base_crowd):
    from pedsense.crowd.aggregate import CROWD_IDENTIFY_OPTIONS, peak_records
    from pedsense.recordings import read_recording
    from pedsense.signal import identify

    write_variants(tmp_path / "recs", base_crowd, 1)
    (task,) = expand_paths([tmp_path / "recs"])
    opts = dict(task.identify_options)
    assert opts == dict(CROWD_IDENTIFY_OPTIONS) and opts["min_bridge_snr_db"] < 12.0
    (mine,) = expand_paths([tmp_path / "recs"], identify_options={"min_bridge_snr_db": 12.0,
                                                                   "find_humps": False})
    assert dict(mine.identify_options) == {"min_bridge_snr_db": 12.0, "find_humps": False}
    # the stored peaks are those of identify() with the crowd options
    r = process_recording(task)
    rec = read_recording(task.path)
    ident = identify(rec, activity=rec.metadata.get("activity"),
                     pedestrian_mass_kg=rec.metadata.get("pedestrian_mass_kg"), **opts)
    assert [p[0] for p in r.peaks] == [p[0] for p in peak_records(ident, len(r.peaks))]
    # the threshold used is stored with the recording; a task built by hand gets it too
    assert r.metadata["min_bridge_snr_db"] == opts["min_bridge_snr_db"]
    from pedsense.crowd.pipeline import RecordingTask

    bare = process_recording(RecordingTask(task.name, task.path))
    assert bare.metadata["min_bridge_snr_db"] == opts["min_bridge_snr_db"]
