"""The library's messages name its own parameters, the CLI's its own flags (GUIDE §2: the
library knows nothing of the CLI).

``ingest_paths`` without ``skip_bad`` used to say "use --skip-bad to store the rest" to a
Python caller, and ``run_tasks`` on a scheduler without Dask "--scheduler needs ...".
"""

from __future__ import annotations

import json
import sys

import pytest

from pedsense.crowd.pipeline import RecordingTask, ingest_paths, run_tasks
from pedsense.errors import InputError
from pedsense.store import Store

from .conftest import FAST, write_variants


def _bad_folder(tmp_path, base_crowd):
    recs = tmp_path / "recs"
    write_variants(recs, base_crowd, 2)
    (recs / "broken-1.csv").write_text("time_s,x\n0,1\n")
    (recs / "broken-2.csv").write_text("time_s,x\n0,1\n")
    return recs


def test_ingest_paths_names_skip_bad_not_the_cli_flag(tmp_path, base_crowd):
    recs = _bad_folder(tmp_path, base_crowd)
    with Store(f"sqlite:///{tmp_path / 'm.db'}", raw_dir=tmp_path / "raw", durable=False) as s:
        s.add_bridge("B", span_m=33.0)
        with pytest.raises(InputError) as info:
            ingest_paths(s, "B", [recs], identify_options=FAST)
        assert s.recording_count("B") == 0
    exc = info.value
    msg = str(exc)
    assert "--" not in msg, msg
    assert msg.endswith("; nothing stored (skip_bad=True stores the rest)"), msg
    assert "(and 1 more)" in msg and "\n" not in msg
    from pedsense.crowd.pipeline import UnreadableFilesError

    assert isinstance(exc, UnreadableFilesError)
    # the two broken files, in input order, each with its own one-line reason
    assert len(exc.errors) == 2
    assert "broken-1.csv" in exc.errors[0] and "broken-2.csv" in exc.errors[1]
    assert exc.summary == f"{exc.errors[0]} (and 1 more); nothing stored"


def test_the_cli_names_its_flag_in_one_line(tmp_path, base_crowd, run_cli, db):
    recs = _bad_folder(tmp_path, base_crowd)
    res = run_cli("ingest", recs, "--bridge", "B", "--db", db, "--quick", "-q")
    assert res.code == 2, (res.out, res.err)
    lines = res.err.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in res.err, res.err
    assert lines[0].startswith("error: ") and "broken-1.csv" in lines[0], lines[0]
    assert lines[0].endswith("(and 1 more); nothing stored (use --skip-bad to store the rest)")
    assert "skip_bad" not in lines[0]
    listed = json.loads(run_cli("bridge", "list", "--db", db, "--json").out)
    assert listed[0]["recordings"] == 0


def test_run_tasks_without_dask_names_its_argument(monkeypatch, tmp_path):
    monkeypatch.setitem(sys.modules, "distributed", None)  # import distributed: ImportError
    task = RecordingTask(str(tmp_path / "a.csv"), str(tmp_path / "a.csv"))
    with pytest.raises(InputError) as info:
        run_tasks([task], scheduler="tcp://127.0.0.1:1")
    msg = str(info.value)
    assert "--" not in msg and "scheduler=" in msg and "pedsense[dask]" in msg, msg


def test_ingest_scheduler_without_dask_names_the_flag(monkeypatch, tmp_path, run_cli, db):
    import importlib.util

    real = importlib.util.find_spec
    monkeypatch.setattr(importlib.util, "find_spec",
                        lambda name, *a: None if name == "distributed" else real(name, *a))
    (tmp_path / "recs").mkdir()
    res = run_cli("ingest", tmp_path / "recs", "--bridge", "B", "--db", db,
                  "--scheduler", "tcp://127.0.0.1:1")
    assert res.code == 2 and len(res.err.strip().splitlines()) == 1, res.err
    assert "--scheduler needs Dask distributed: pip install 'pedsense[dask]'" in res.err
