"""Progress bars go to a terminal only: redirected stderr holds nothing but the messages.

A rich progress bar on a stderr that is not a terminal cannot redraw itself; what it left
behind (a blank line) made an error two lines, the first one empty.
"""

from __future__ import annotations

import json

import numpy as np

from pedsense.recordings.pedsense_csv import write_pedsense_csv


def _walk_csv(path):
    t = np.arange(0, 10, 0.01)
    rng = np.random.default_rng(0)
    a = np.sin(2 * np.pi * 2.0 * t) + 0.05 * np.sin(2 * np.pi * 3.6 * t) \
        + 0.01 * rng.standard_normal(t.size)
    write_pedsense_csv(path, t, [a], {"pedestrians": [{"activity": "walking"}]})
    return path


def test_ingest_error_is_exactly_one_line_on_a_redirected_stderr(tmp_path, run_cli, db):
    bad = tmp_path / "bad.csv"
    bad.write_text("time,az\n")
    res = run_cli("ingest", bad, "--bridge", "B", "--db", db)  # no --quiet: the bar is asked for
    assert res.code == 2
    assert res.err.startswith("error: ") and res.err.count("\n") == 1, repr(res.err)
    assert "bad.csv" in res.err


def test_ingest_success_leaves_stderr_empty(tmp_path, run_cli, db):
    res = run_cli("ingest", _walk_csv(tmp_path / "walk.csv"), "--bridge", "B", "--db", db,
                  "--quick")
    assert res.code == 0, res.err
    assert res.err == "", repr(res.err)
    assert "1 stored" in res.out


def test_validate_json_leaves_stderr_empty(run_cli):
    res = run_cli("validate", "--cases", "1", "--workers", "1", "--json")
    assert res.code == 0, res.err
    assert res.err == "", repr(res.err)
    assert json.loads(res.out)["cases"] == 1
