"""pedsense ingest with bad files: each is that file's failure (one line), never a crash.

Without --skip-bad a bad file stops the ingest with nothing stored; with it the
bad file is listed and the rest are stored.
"""

from __future__ import annotations

import json
import os
import zipfile
from pathlib import Path

import numpy as np
import pytest

from pedsense.crowd.pipeline import expand_paths, ingest_paths, process_recording
from pedsense.recordings.pedsense_csv import write_pedsense_csv
from pedsense.store import Store

from .conftest import FAST, write_variants

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


def _stored(run_cli, db) -> int:
    return json.loads(run_cli("bridge", "list", "--db", db, "--json").out)[0]["recordings"]


def _skipped(res) -> list[str]:
    assert "Traceback" not in res.err, res.err
    return [ln for ln in res.err.strip().splitlines() if ln.startswith("skipped: ")]


@pytest.mark.parametrize("sidecar", [[1, 2], {"bridge": 5}, {"pedestrians": 5},
                                     {"pedestrians": None}, {"bridge": {"length_m": -33}}])
def test_sidecar_of_the_wrong_shape_fails_only_its_file(tmp_path, run_cli, db, base_crowd,
                                                        sidecar):
    recs = tmp_path / "recs"
    paths = write_variants(recs, base_crowd, 3)
    paths[1].with_suffix(".json").write_text(json.dumps(sidecar))
    res = run_cli("ingest", recs, "--bridge", "B", "--db", db, "--quick", "-q")
    assert res.code == 2 and len(res.err.strip().splitlines()) == 1, res.err
    assert "Traceback" not in res.err and "nothing stored" in res.err
    assert res.err.rstrip().endswith("(use --skip-bad to store the rest)"), res.err
    assert str(paths[1].with_suffix(".json")) in res.err
    assert _stored(run_cli, db) == 0
    res = run_cli("ingest", recs, "--bridge", "B", "--db", db, "--quick", "-q", "--skip-bad",
                  "--workers", "2")
    assert res.code == 0, res.err
    skipped = _skipped(res)
    assert len(skipped) == 1 and str(paths[1].with_suffix(".json")) in skipped[0]
    assert "2 stored, 0 already ingested, 1 failed" in res.out
    assert _stored(run_cli, db) == 2


def test_a_reader_bug_is_a_named_failure_of_its_file(tmp_path, base_crowd, monkeypatch):
    """A bug (not an input error) surfaces as that file's failure, with its type; no crash."""
    import pedsense.recordings.io as rio

    real = rio.read_pedsense_csv

    def buggy(path):
        if Path(path).name == "rec-0001.csv":
            raise TypeError("object of type 'int' has no len()")
        return real(path)

    monkeypatch.setattr(rio, "read_pedsense_csv", buggy)
    write_variants(tmp_path / "recs", base_crowd, 3)
    with Store(f"sqlite:///{tmp_path / 'm.db'}", raw_dir=tmp_path / "raw", durable=False) as s:
        s.add_bridge("B", span_m=33.0)
        rep = ingest_paths(s, "B", [tmp_path / "recs"], identify_options=FAST, skip_bad=True)
        assert rep.stored == 2 and len(rep.failed) == 1
        err = rep.failed[0].error
        assert "rec-0001.csv" in err and "internal error" in err and "TypeError" in err
        assert "\n" not in err


def _member_bytes(tmp_path, k, base_crowd) -> tuple[bytes, bytes]:
    p = write_variants(tmp_path / f"m{k}", base_crowd, k + 1)[k]
    return p.read_bytes(), p.with_suffix(".json").read_bytes()


def test_zip_member_names_are_normalised(tmp_path, run_cli, db, base_crowd):
    z = tmp_path / "z3.zip"
    a, a_side = _member_bytes(tmp_path, 1, base_crowd)
    b, _ = _member_bytes(tmp_path, 2, base_crowd)
    with zipfile.ZipFile(z, "w") as zf:
        zf.writestr("./walk10.csv", a)
        zf.writestr("./walk10.json", a_side)
        zf.writestr("x//walk11.csv", b)
    tasks = expand_paths([z])
    assert sorted(t.name for t in tasks) == [f"{z}/walk10.csv", f"{z}/x/walk11.csv"]
    assert next(t for t in tasks if t.name.endswith("walk10.csv")).sidecar == a_side
    res = run_cli("ingest", z, "--bridge", "B", "--db", db, "--quick", "-q")
    assert res.code == 0, res.err
    assert "2 stored, 0 already ingested, 0 failed" in res.out
    assert _stored(run_cli, db) == 2


def test_zip_members_that_leave_the_archive_or_repeat_a_name_are_not_read(tmp_path, base_crowd):
    z = tmp_path / "evil.zip"
    a, _ = _member_bytes(tmp_path, 1, base_crowd)
    with zipfile.ZipFile(z, "w") as zf:
        zf.writestr("ok.csv", a)
        zf.writestr("./ok.csv", a)
        zf.writestr("../outside.csv", a)
    tasks = expand_paths([z], identify_options=FAST)
    results = {t.name: process_recording(t) for t in tasks}
    assert results[f"{z}/ok.csv"].ok
    errors = sorted(r.error for r in results.values() if not r.ok)
    assert len(errors) == 2
    assert "'../outside.csv' leaves the archive" in errors[0]
    assert "'./ok.csv' repeats another member's name" in errors[1]
    assert not (tmp_path.parent / "outside.csv").exists()


def test_zip_member_errors_name_the_member_not_a_temporary_copy(tmp_path, run_cli, db,
                                                                base_crowd):
    z = tmp_path / "zmix.zip"
    good, good_side = _member_bytes(tmp_path, 1, base_crowd)
    with zipfile.ZipFile(z, "w") as zf:
        zf.writestr("a/good.csv", good)
        zf.writestr("a/good.json", good_side)
        zf.writestr("b/bad.csv", "time,ax,ay,az\n")
        zf.writestr("b/side.csv", good)
        zf.writestr("b/side.json", '{"pedestrians": 5}')
    res = run_cli("ingest", z, "--bridge", "B", "--db", db, "--quick", "-q", "--skip-bad")
    assert res.code == 0, res.err
    skipped = sorted(_skipped(res))
    assert skipped == [f"skipped: {z}/b/bad.csv: no data rows",
                       f"skipped: {z}/b/side.csv: {z}/b/side.json: sidecar 'pedestrians' must be "
                       "a list, got 5"]
    assert "pedsense-" not in res.err
    assert "1 stored" in res.out


def test_truncated_zip_is_called_corrupt(tmp_path, run_cli, db, base_crowd):
    z = tmp_path / "batch.zip"
    a, _ = _member_bytes(tmp_path, 1, base_crowd)
    with zipfile.ZipFile(z, "w") as zf:
        zf.writestr("a.csv", a)
        zf.writestr("b.csv", a + b"\n")
    cut = tmp_path / "cut.zip"
    cut.write_bytes(z.read_bytes()[: len(a) // 2])
    res = run_cli("ingest", cut, "--bridge", "B", "--db", db, "--quick", "-q")
    assert res.code == 2 and len(res.err.strip().splitlines()) == 1, res.err
    assert "corrupt or truncated zip" in res.err and str(cut) in res.err


def test_multi_pedestrian_file_says_what_ingest_needs(tmp_path, run_cli, db):
    two = tmp_path / "good" / "two.csv"
    assert run_cli("simulate", EXAMPLES / "two-pedestrians.toml", "--out", two).code == 0
    res = run_cli("ingest", two, "--bridge", "B", "--db", db, "--quick", "-q")
    assert res.code == 2 and len(res.err.strip().splitlines()) == 1, res.err
    assert "--column" not in res.err  # ingest has no such option
    assert "2 pedestrian columns" in res.err and "one CSV per pedestrian" in res.err
    assert _stored(run_cli, db) == 0


def test_short_and_constant_records_are_not_stored(tmp_path, run_cli, db, base_crowd):
    recs = tmp_path / "recs"
    write_variants(recs, base_crowd, 2)
    t = np.arange(20) / 100
    write_pedsense_csv(recs / "short.csv", t, [np.sin(t)])
    t = np.arange(2000) / 100
    write_pedsense_csv(recs / "flat.csv", t, [np.zeros_like(t)])
    res = run_cli("ingest", recs, "--bridge", "B", "--db", db, "--quick", "-q", "--skip-bad")
    assert res.code == 0, res.err
    skipped = sorted(_skipped(res))
    assert len(skipped) == 2
    assert "flat.csv" in skipped[0] and "constant" in skipped[0]
    assert "short.csv" in skipped[1] and "too short" in skipped[1]
    assert _stored(run_cli, db) == 2


def test_only_bridge_add_creates_a_database(tmp_path, run_cli):
    """A mistyped --db path for a reading command (or ingest) is an error, not a new empty
    database; `bridge add` creates the file."""
    from clihelpers import one_line_error

    url = f"sqlite:///{tmp_path / 'typo' / 'mon.db'}"
    for args in (("bridge", "list"), ("bridge", "status", "B"),
                 ("ingest", str(tmp_path), "--bridge", "B")):
        one_line_error(run_cli(*args, "--db", url), "no pedsense database at", "bridge add")
    assert not (tmp_path / "typo").exists()
    from pedsense.store import StoreNotFoundError

    with pytest.raises(StoreNotFoundError, match="no pedsense database"):
        Store(url, create=False)
    one_line_error(run_cli("bridge", "list", "--db", url), f"--db {url}` creates it")
    # bad arguments to `bridge add` are refused before the database is created
    one_line_error(run_cli("bridge", "add", "B", "--span", "-3", "--db", url), "span")
    assert not (tmp_path / "typo").exists()
    assert run_cli("bridge", "add", "B", "--span", "33", "--db", url).code == 0
    assert json.loads(run_cli("bridge", "list", "--db", url, "--json").out)[0]["name"] == "B"


def test_bridge_list_on_a_fresh_machine_says_no_bridges(tmp_path, run_cli, monkeypatch):
    """No --db, no $PEDSENSE_DB_URL and nothing stored yet: an empty list, not an error, and
    still no database file (the default location's folder is not created either)."""
    monkeypatch.delenv("PEDSENSE_DB_URL", raising=False)
    monkeypatch.setenv("PEDSENSE_DATA_DIR", str(tmp_path / "data"))
    r = run_cli("bridge", "list")
    assert r.code == 0 and "no bridges yet" in r.out
    assert json.loads(run_cli("bridge", "list", "--json").out) == []
    assert not (tmp_path / "data").exists()
    from clihelpers import one_line_error

    one_line_error(run_cli("bridge", "status", "B"), "no pedsense database at")


def test_a_symbolic_link_loop_in_a_folder_is_walked_once(tmp_path, run_cli, db, base_crowd):
    """``ln -s $PWD/recs recs/loop`` used to be followed about 40 levels deep (until the
    path was too long): each file became 41 tasks, reported as 40 "already ingested"."""
    paths = write_variants(tmp_path / "recs", base_crowd, 2)
    (tmp_path / "recs" / "loop").symlink_to(tmp_path / "recs", target_is_directory=True)
    (tmp_path / "recs" / "sub").mkdir()
    (tmp_path / "recs" / "sub" / "up").symlink_to(tmp_path / "recs", target_is_directory=True)
    res = run_cli("ingest", tmp_path / "recs", tmp_path / "recs" / "loop", "--bridge", "B",
                  "--db", db, "--quick")
    assert res.code == 0, res.err
    assert "2 stored, 0 already ingested, 0 failed" in " ".join(res.out.split()), res.out
    with Store(db) as store:
        assert sorted(r.source_name for r in store.recordings("B")) == [p.name for p in paths]


@pytest.mark.skipif(not hasattr(os, "mkfifo"), reason="needs FIFOs")
def test_a_fifo_named_on_the_command_line_is_refused_unopened(tmp_path, run_cli, db):
    """It used to hang for ever: zipfile.is_zipfile opened it, waiting for a writer."""
    fifo = tmp_path / "f.csv"
    os.mkfifo(fifo)
    res = run_cli("ingest", fifo, "--bridge", "B", "--db", db)
    assert res.code == 2 and "named pipe (FIFO)" in res.err, res.err
    assert len(res.err.strip().splitlines()) == 1
    assert _stored(run_cli, db) == 0
