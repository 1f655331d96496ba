"""--help says what the commands accept, and the commands accept what --help says.

The CLI is built on typer, whose help showed a ``<bool>`` value for every flag (``--json
true`` is refused) and ``<float,float>...`` for ``--band`` (which took ``1 10`` only).
These tests hold every command to its help text, and check input errors that belong to
the CLI (a position off the span).
"""

from __future__ import annotations

import json
import re

import numpy as np
import pytest

from pedsense.recordings.pedsense_csv import write_pedsense_csv

COMMANDS = [(), ("identify",), ("inspect",), ("ingest",), ("simulate",), ("modes",),
            ("reproduce",), ("sweep",), ("validate",), ("bridge",), ("bridge", "add"),
            ("bridge", "set"), ("bridge", "list"), ("bridge", "status")]


def _help(run_cli, *cmd: str) -> str:
    res = run_cli(*cmd, "--help")
    assert res.code == 0, res.err
    return res.out


def _walk(tmp_path, n_cols: int = 1):
    t = np.arange(0, 20, 0.01)
    rng = np.random.default_rng(0)
    cols = [np.sin(2 * np.pi * 3.6 * t) * np.exp(-0.02 * t) + 0.01 * rng.standard_normal(t.size)
            for _ in range(n_cols)]
    path = tmp_path / "rec.csv"
    write_pedsense_csv(path, t, cols)
    return path


@pytest.mark.parametrize("cmd", COMMANDS, ids=lambda c: " ".join(c) or "pedsense")
def test_no_flag_is_shown_taking_a_value(run_cli, cmd):
    out = _help(run_cli, *cmd)
    assert "<bool>" not in out, out


def test_json_flag_takes_no_value(run_cli, tmp_path):
    res = run_cli("identify", _walk(tmp_path), "--json", "true")
    assert res.code == 2 and "true" in res.err, res.err
    assert res.err.strip().count("\n") == 0, res.err


def test_band_help_shows_lo_hi_and_both_forms_work(run_cli, tmp_path):
    out = _help(run_cli, "identify")
    assert "<float,float>" not in out
    assert re.search(r"--band\s+LO HI", out), out
    p = _walk(tmp_path)
    for args in (("--band", "1", "10"), ("--band", "1,10"), ("--band=1,10")):
        res = run_cli("identify", p, "--json", *(args if isinstance(args, tuple) else (args,)))
        assert res.code == 0, (args, res.err)
        assert json.loads(res.out)["band_hz"] == [1.0, 10.0], args


def test_band_with_three_values_is_an_error(run_cli, tmp_path):
    res = run_cli("identify", _walk(tmp_path), "--band", "1,5,10")
    assert res.code == 2 and res.err.startswith("error: ") and res.err.count("\n") == 1, res.err
    assert "Option '--band' requires 2 arguments" in res.err, res.err


def test_column_by_short_pedestrian_name(run_cli, tmp_path):
    """``--column pedestrian_2`` (what the help calls its name) picks that pedestrian."""
    from clihelpers import one_line_error

    p = _walk(tmp_path, n_cols=2)
    full = run_cli("inspect", p, "--column", "pedestrian_2_acceleration_mps2", "--json")
    short = run_cli("inspect", p, "--column", "pedestrian_2", "--json")
    number = run_cli("inspect", p, "--column", "2", "--json")
    assert full.code == short.code == number.code == 0, (short.err, number.err)
    assert json.loads(short.out) == json.loads(full.out) == json.loads(number.out)
    assert run_cli("identify", p, "--column", "pedestrian_1", "--json").code == 0
    one_line_error(run_cli("inspect", p, "--column", "pedestrian"), "rec.csv", "'pedestrian'",
                   "pedestrian_1_acceleration_mps2, pedestrian_2_acceleration_mps2")
    one_line_error(run_cli("inspect", p, "--column", "pedestrian_3"), "rec.csv", "'pedestrian_3'")


def test_column_short_name_is_not_a_prefix_of_a_longer_number(run_cli, tmp_path):
    """``pedestrian_1`` is pedestrian 1, not also pedestrian 10, 11, ..."""
    t = np.arange(0, 10, 0.01)
    cols = [np.sin(2 * np.pi * (1 + 0.3 * i) * t) for i in range(11)]
    p = tmp_path / "many.csv"
    write_pedsense_csv(p, t, cols)
    from pedsense.recordings import read_recording

    assert read_recording(p, column="pedestrian_1").metadata["column"] == \
        "pedestrian_1_acceleration_mps2"
    assert read_recording(p, column="pedestrian_11").metadata["column"] == \
        "pedestrian_11_acceleration_mps2"


@pytest.mark.parametrize("args", [
    ("--position", "100", "--span", "33"),
    ("--position", "-1"),
    ("--position", "100", "--span", "33", "--activity", "standing", "--pedestrian-mass", "70",
     "--bridge-mass-per-length", "224"),
])
def test_position_off_the_span_is_an_input_error(run_cli, tmp_path, args):
    from clihelpers import one_line_error

    one_line_error(run_cli("identify", _walk(tmp_path), *args), "--position must lie on the span")


def test_position_on_the_span_is_fine(run_cli, tmp_path):
    for pos in ("0", "9.9", "33"):
        res = run_cli("identify", _walk(tmp_path), "--position", pos, "--span", "33", "--json")
        assert res.code == 0, (pos, res.err)
        # the record's 3.6 Hz mode is still what is identified
        assert abs(json.loads(res.out)["bridge_frequencies_hz"][0] - 3.6) < 0.01, (pos, res.out)


def test_a_baseline_with_several_pedestrians_is_chosen_with_baseline_column(run_cli, tmp_path):
    """The bad-input audit (L9): the advice was "choose one with --column", but --column picks
    FILE's column, so a two-pedestrian baseline could not be used at all."""
    from clihelpers import one_line_error

    base = _walk(tmp_path, n_cols=2).rename(tmp_path / "two.csv")
    main = _walk(tmp_path)
    r = run_cli("identify", main, "--baseline", base)
    one_line_error(r, "two.csv: several pedestrian columns", "choose one with --baseline-column")
    assert "with --column" not in r.err
    one_line_error(run_cli("identify", main, "--baseline", base, "--baseline-column", "3"),
                   "two.csv", "'3'")
    for col in ("2", "pedestrian_1"):
        r = run_cli("identify", main, "--baseline", base, "--baseline-column", col, "--json")
        assert r.code == 0, r.err
    # FILE's own columns are still --column's
    one_line_error(run_cli("identify", base), "choose one with --column")
    one_line_error(run_cli("identify", main, "--baseline-column", "2"),
                   "--baseline-column applies to --baseline")
    assert "--baseline-column" in _help(run_cli, "identify")


@pytest.mark.parametrize("cmd", ["identify", "inspect"])
def test_format_help_lists_every_reader_format(run_cli, cmd):
    """identify's --format said only "Input format (default: auto)" (the newcomer review)."""
    import re

    from pedsense.recordings.io import FORMATS

    text = " ".join(re.sub(r"[│╭╮╰╯─]", " ", run_cli(cmd, "--help").out).split())
    listed = re.search(r"Force a format: ([a-z, -]+)\.", text)
    assert listed is not None, text
    assert [f.strip() for f in listed.group(1).split(",")] == list(FORMATS)


def test_the_command_line_starts_without_identification_or_scipy_signal():
    """`pedsense --help` took 1.5 s: the crowd commands imported pedsense.crowd, whose package
    imported identification and scipy.signal (0.55 s without). In a fresh interpreter."""
    import subprocess
    import sys

    code = ("import sys, pedsense.cli; pedsense.cli._register(); "
            "print(sorted(m for m in ('scipy.signal', 'pedsense.signal.identify', "
            "'pedsense.crowd.aggregate') if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]", out.stdout


def test_the_crowd_package_still_gives_its_names():
    import pedsense.crowd as crowd
    from pedsense.crowd import CrowdPeaks, consensus, track

    assert crowd.consensus is consensus and crowd.track is track
    assert CrowdPeaks.__module__ == "pedsense.crowd.aggregate"
    assert set(crowd.__all__) <= set(dir(crowd))
    with pytest.raises(AttributeError):
        crowd.no_such_name  # noqa: B018


def test_json_text_puts_scalar_lists_on_one_line_and_parses_the_same():
    import json

    from pedsense.cli import json_text

    obj = {"bridge": "B", "ids": [1, 2, 3], "ci_hz": (3.5, 3.6), "empty": [], "none": {},
           "modes": [{"f": 3.5, "ids": [7, 8]}, {"f": float("nan"), "ids": []}],
           "mixed": [1, [2, 3]], "text": ['a "quote"', "é"]}
    text = json_text(obj)
    assert '"ids": [1, 2, 3]' in text and '"ci_hz": [3.5, 3.6]' in text
    assert '      "ids": [7, 8]' in text  # nested dicts still indented
    assert text.count("\n") == json.dumps(obj, indent=2).count("\n") - 16  # 4+3+3+3+3 lines
    assert json.dumps(json.loads(text)) == json.dumps(json.loads(json.dumps(obj)))
