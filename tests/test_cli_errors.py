"""Command-line errors: one line naming the problem, exit code 2, nothing half-written."""

from __future__ import annotations

import json

import pytest


@pytest.mark.parametrize("args, says", [
    (("reproduce", "--workers", "0"), "Invalid value for '--workers': Input should be greater than or equal to 1"),
    (("identify", "--speed", "abc", "x.csv"), "Invalid value for '--speed'"),
    (("nosuchcommand",), "No such command 'nosuchcommand'"),
    (("bridge", "add", "X"), "Missing option '--span'"),
    (("validate", "--seed", "-1", "--cases", "2"), "--seed must be a non-negative integer, got -1"),
    (("validate", "--crowd", "--crossings", "0"), "--crossings must be between 1 and 1,000, got 0"),
    (("validate", "--hinted"), "--hinted applies to the crowd metric: add --crowd"),
    (("validate", "--crossings", "5"), "--crossings applies to the crowd metric: add --crowd"),
    (("validate", "--cases", "100000000"),                 # ran for weeks with no word
     "--cases must be between 1 and 100,000, got 100000000"),
    (("validate", "--crowd", "--cases", "1", "--crossings", "100000000"),
     "--crossings must be between 1 and 1,000, got 100000000"),
    (("reproduce", "table3", "--seeds", "100000000"),
     "Invalid value for '--seeds': Input should be less than or equal to 1000"),
])
def test_usage_and_option_errors_are_one_line(run_cli, args, says):
    r = run_cli(*args)
    assert r.code == 2
    lines = r.err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: "), r.err
    assert says in lines[0], lines[0]
    assert r.out == ""  # no progress bar drawn before the error


def _ingest_six_standing_records(tmp_path, run_cli, db, bridge):
    """Six 12 s standing records of a 3.6 Hz mode, two a day over three days, ingested."""
    from datetime import UTC, datetime, timedelta

    import numpy as np

    from pedsense.recordings.pedsense_csv import write_pedsense_csv

    t = np.arange(0, 12, 0.01)
    recs = tmp_path / "recs"
    recs.mkdir()
    for i in range(6):
        rng = np.random.default_rng(i)
        a = 1e-3 * np.sin(2 * np.pi * 3.6 * t) + 1e-4 * rng.standard_normal(t.size)
        start = datetime(2026, 3, 2, 7, tzinfo=UTC) + timedelta(hours=12 * i)
        write_pedsense_csv(recs / f"r{i}.csv", t, [a], {"pedestrians": [
            {"activity": "standing", "start_time_utc": start.isoformat()}]})
    r = run_cli("ingest", recs, "--bridge", bridge, "--db", db, "--quick", "-q")
    assert r.code == 0 and "6 stored" in r.out, (r.out, r.err)


def test_bridge_status_checks_and_leaves_no_saved_windows(tmp_path, run_cli, monkeypatch):
    """Bad settings, and a plot that cannot be written, leave the history tables empty even
    with --save; a good --save fills them (so the check can see saved windows)."""
    import pedsense.cli._files as files_mod
    from pedsense.errors import InputError
    from pedsense.store import Store

    monkeypatch.setenv("PEDSENSE_RAW_DIR", str(tmp_path / "raw"))
    db = f"sqlite:///{tmp_path / 'm.db'}"
    assert run_cli("bridge", "add", "Foot A", "--span", "33", "--db", db).code == 0
    _ingest_six_standing_records(tmp_path, run_cli, db, "Foot A")
    span = "window length must be between 1 hour and 36525 days"
    flags = "k_sigma must be a positive number and threshold_pct a number >= 0"
    for args, says in ((("--window", "1e-9"), span), (("--window", "1e12"), span),
                       (("--k-sigma", "nan"), flags), (("--threshold-pct", "nan"), flags),
                       (("--plot", tmp_path / "h.txt"), "unsupported image format '.txt'"),
                       (("--estimator", "mean"), "--estimator must be one of one-sided, "
                                                  "trimmed-mean, median, got 'mean'")):
        r = run_cli("bridge", "status", "Foot A", "--db", db, "--window", "day", "--save", *args)
        assert r.code == 2 and len(r.err.strip().splitlines()) == 1, (args, r.err)
        assert says in r.err, (args, r.err)

    def no_disk(*_a, **_k):
        raise InputError("--plot h.png: No space left on device")

    monkeypatch.setattr(files_mod, "write_figure", no_disk)
    r = run_cli("bridge", "status", "Foot A", "--db", db, "--window", "day", "--save",
                "--plot", tmp_path / "h.png")
    assert r.code == 2 and "No space left on device" in r.err, r.err
    with Store(db, create=False) as s:
        assert s.consensus_history("Foot A", latest_only=False) == []
    monkeypatch.undo()
    r = run_cli("bridge", "status", "Foot A", "--db", db, "--window", "day", "--save", "--json")
    assert r.code == 0, r.err
    saved = json.loads(r.out)["saved_windows"]
    with Store(db, create=False) as s:
        assert saved == 3 and len(s.consensus_history("Foot A", latest_only=False)) == saved
    # again with nothing changed: no copies; with another setting: every window again
    again = json.loads(run_cli("bridge", "status", "Foot A", "--db", db, "--window", "day",
                               "--save", "--json").out)
    assert (again["saved_windows"], again["unchanged_windows"]) == (0, 3)
    other = run_cli("bridge", "status", "Foot A", "--db", db, "--window", "day", "--save",
                    "--k-sigma", "4")
    assert other.code == 0 and "saved 3 window(s)" in other.out, other.out
    with Store(db, create=False) as s:
        assert len(s.consensus_history("Foot A", latest_only=False)) == 6


def test_version(run_cli):
    from pedsense import __version__

    r = run_cli("--version")
    assert r.code == 0 and r.out.strip() == f"pedsense {__version__}"


def test_no_arguments_shows_the_help_without_an_error_line(run_cli):
    r = run_cli()
    assert "Usage" in r.out + r.err and "error:" not in r.err


def test_identify_band_above_a_slow_sensors_nyquist_names_the_file(tmp_path, run_cli):
    import numpy as np

    from clihelpers import one_line_error

    t = np.arange(0, 20, 0.02)  # 50 Hz
    p = tmp_path / "fifty.csv"
    p.write_text("time,acc\n" + "\n".join(f"{x:.2f},{np.sin(2 * np.pi * 3.6 * x):.6f}" for x in t))
    one_line_error(run_cli("identify", p, "--band", "1", "40"), "fifty.csv", "25 Hz (Nyquist)")
    assert run_cli("identify", p, "--band", "1", "20").code == 0
    # a slower rigid-ground baseline is fine: identify uses it up to its own band
    t2 = np.arange(0, 20, 0.01)  # 100 Hz
    main = tmp_path / "main100.csv"
    main.write_text("time,acc\n" + "\n".join(f"{x:.2f},{np.sin(2 * np.pi * 3.6 * x):.6f}"
                                              for x in t2))
    assert run_cli("identify", main, "--baseline", p, "--band", "1", "40").code == 0


@pytest.mark.parametrize("args", [
    ("simulate", "scenario.toml", "--out", ""),       # a traceback before (the bad-input audit)
    ("simulate", "scenario.toml", "--out="),
    ("reproduce", "table3", "--out", ""),            # wrote table3.* into the current folder
    ("identify", ""),
    ("identify", "--", ""),
    ("identify", "rec.csv", "--plot", ""),
    ("inspect", "rec.csv", "--plot="),
    ("ingest", "", "--bridge", "B"),
])
def test_an_empty_path_is_refused_in_one_line_and_writes_nothing(tmp_path, run_cli, monkeypatch,
                                                                args):
    """typer reads "" as Path("."), the current folder: refused before anything runs."""
    line = _refused_in_a_folder_of_inputs(tmp_path, run_cli, monkeypatch, args)
    assert "is an empty path" in line


def _refused_in_a_folder_of_inputs(tmp_path, run_cli, monkeypatch, args) -> str:
    """Run ``args`` in ``tmp_path`` beside an empty scenario.toml and a one-row rec.csv; assert
    exit 2, one error line, nothing written; return the line."""
    monkeypatch.chdir(tmp_path)
    monkeypatch.setenv("PEDSENSE_RAW_DIR", str(tmp_path / "raw"))
    (tmp_path / "scenario.toml").write_text("")
    (tmp_path / "rec.csv").write_text("time,acc\n0,0\n")
    before = sorted(p.name for p in tmp_path.iterdir())
    r = run_cli(*args)
    assert r.code == 2, r.err
    lines = r.err.strip().splitlines()
    assert len(lines) == 1, r.err
    assert sorted(p.name for p in tmp_path.iterdir()) == before
    return lines[0]


def test_an_empty_value_of_a_text_option_is_still_accepted(tmp_path, run_cli, monkeypatch):
    monkeypatch.setenv("PEDSENSE_RAW_DIR", str(tmp_path / "raw"))
    db = f"sqlite:///{tmp_path / 'm.db'}"
    r = run_cli("bridge", "add", "A", "--span", "30", "--notes", "", "--db", db)
    assert r.code == 0, r.err


def test_numpy_warnings_do_not_break_the_one_line_error(tmp_path):
    """An absurd ambient force overflowed with two numpy RuntimeWarnings on stderr before the
    error line (the bad-input audit). In a subprocess: pytest records warnings itself."""
    import subprocess
    import sys

    toml = tmp_path / "force.toml"
    toml.write_text(
        "[bridge]\nlength_m = 33.0\nflexural_rigidity_Nm2 = 1.389e9\nmass_per_length_kgm = 224.0\n"
        "elements = 10\n[ambient]\nforce_std_N = 1e308\n[simulation]\nduration_s = 2.0\n"
        "sample_rate_hz = 100.0\n[[pedestrians]]\nactivity = \"standing\"\nmass_kg = 60.0\n"
        "position_m = 9.9\n")
    r = subprocess.run([sys.executable, "-m", "pedsense", "simulate", str(toml), "--out",
                        str(tmp_path / "out.csv")], capture_output=True, text=True, timeout=120)
    assert r.returncode == 2, r.stderr
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: "), r.stderr
    assert "contains NaN or infinite values" in lines[0], lines[0]
    assert not (tmp_path / "out.csv").exists()


def test_impossible_hints_and_bridge_fields_are_refused(tmp_path, run_cli, monkeypatch):
    """The bad-input audit (H3-H5): a pedestrian of 1e308 kg "identified" a bridge at 4.8e152
    Hz; a mass per length of 1e-308 kg/m printed Infinity into the JSON; a span of 1e308 m
    stored a modal mass of inf kg that broke every later `bridge status`; `ingest
    --pedestrian-mass 1e308` stored it. Each is one line, exit 2, and nothing stored."""
    import numpy as np

    from pedsense.recordings.pedsense_csv import write_pedsense_csv

    monkeypatch.setenv("PEDSENSE_RAW_DIR", str(tmp_path / "raw"))
    t = np.arange(0, 20, 0.01)
    rec = tmp_path / "rec.csv"
    write_pedsense_csv(rec, t, [1e-3 * np.sin(2 * np.pi * 3.6 * t)
                                + 1e-4 * np.random.default_rng(0).standard_normal(t.size)])
    db = f"sqlite:///{tmp_path / 'm.db'}"
    assert run_cli("bridge", "add", "B", "--span", "33", "--db", db).code == 0
    cases = [
        # identify names its flags (the library its parameters: pedestrian_mass_kg)
        (("identify", rec, "--pedestrian-mass", "1e308"), "--pedestrian-mass must be between"),
        (("identify", rec, "--span", "33", "--activity", "standing",
          "--bridge-mass-per-length", "1e-308"), "--bridge-mass-per-length must be between"),
        (("identify", rec, "--activity", "walking", "--speed", "400"), "--speed must be"),
        (("bridge", "add", "C", "--span", "1e308", "--db", db), "bridge span must be between"),
        (("bridge", "add", "C", "--span", "1e-300", "--db", db), "bridge span must be between"),
        (("bridge", "set", "B", "--mass-per-length", "1e308", "--db", db),
         "bridge mass per length must be between"),
        (("ingest", rec, "--bridge", "B", "--pedestrian-mass", "1e308", "--db", db),
         "--pedestrian-mass must be between"),
    ]
    for args, text in cases:
        r = run_cli(*args)
        assert r.code == 2 and text in r.err and r.err.strip().count("\n") == 0, (args, r.err)
    r = run_cli("bridge", "status", "B", "--json", "--db", db)
    assert r.code == 0, r.err
    assert '"recordings": 0' in r.out and "C" not in run_cli("bridge", "list", "--db", db).out


@pytest.mark.parametrize("args", [
    ("validate", "--cases", "3", "--workers", "100000"),  # started hundreds of processes
    ("ingest", "x.csv", "--bridge", "B", "--workers", "100000"),
    ("sweep", "x.toml", "--workers", "100000"),
    ("reproduce", "all", "--out", "r", "--workers", "100000"),
])
def test_absurd_worker_counts_are_refused_before_any_work(run_cli, tmp_path, monkeypatch, args):
    monkeypatch.chdir(tmp_path)
    r = run_cli(*args)
    assert r.code == 2 and "--workers must be between 1 and" in r.err, r.err
    assert r.err.strip().count("\n") == 0 and not list(tmp_path.iterdir())


@pytest.mark.parametrize("command", ["identify", "inspect"])
def test_a_plot_on_a_full_disk_leaves_no_truncated_image(tmp_path, run_cli, monkeypatch, command):
    """The bad-input audit (H2): on a full disk `--plot` left a truncated 64 KiB PNG and a bare
    '[Errno 28]'. A savefig that writes part of the file, then fails, stands in for the disk."""
    import errno

    import numpy as np
    from matplotlib.figure import Figure

    from pedsense.recordings.pedsense_csv import write_pedsense_csv

    t = np.arange(0, 20, 0.01)
    rec = tmp_path / "rec.csv"
    write_pedsense_csv(rec, t, [1e-3 * np.sin(2 * np.pi * 3.6 * t)
                                + 1e-4 * np.random.default_rng(0).standard_normal(t.size)])

    def full(self, fname, *a, **k):
        with open(fname, "wb") as f:
            f.write(b"\x89PNG" + b"\0" * 1000)
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(Figure, "savefig", full)
    out = tmp_path / "plots" / "p.png"
    r = run_cli(command, rec, "--plot", out)
    assert r.code == 2 and r.err.strip().count("\n") == 0, r.err
    assert "--plot" in r.err and "No space left on device" in r.err and str(out.parent) in r.err
    assert not (tmp_path / "plots").exists()


def test_sweep_checks_its_output_before_running(tmp_path, run_cli, monkeypatch):
    """The bad-input audit (M6): `sweep --out afile/x.csv` ran every case, then failed with
    '[Errno 17] File exists'. Now refused first, naming the path."""
    import pedsense.studies.sweep as sweep_mod

    ran = []
    monkeypatch.setattr(sweep_mod, "run_sweep", lambda *a, **k: ran.append(1))
    spec = tmp_path / "s.toml"
    spec.write_text((__import__("pathlib").Path(sweep_mod.__file__).parent
                     / "example_sweep.toml").read_text())
    (tmp_path / "afile").write_text("x")
    r = run_cli("sweep", spec, "--out", tmp_path / "afile" / "x.csv")
    assert r.code == 2 and "cannot create files in" in r.err and "afile" in r.err, r.err
    assert not ran


def test_sigterm_leaves_no_staged_output(tmp_path):
    """The bad-input audit (M5): SIGTERM (`kill`, `timeout`, a cancelled CI job) skipped the
    clean-up that Ctrl-C runs, leaving `.pedsense-*.tmp` in `reproduce --out`."""
    import signal
    import subprocess
    import sys
    import time

    out = tmp_path / "r"
    out.mkdir()
    p = subprocess.Popen([sys.executable, "-m", "pedsense", "reproduce", "table3", "--out",
                          str(out), "--seeds", "60"], stdout=subprocess.DEVNULL,
                         stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 60
    while not list(out.iterdir()) and time.monotonic() < deadline:  # staging has begun
        time.sleep(0.05)
    assert list(out.iterdir()), "reproduce never started writing"
    time.sleep(0.5)
    p.send_signal(signal.SIGTERM)
    p.wait(timeout=60)
    assert p.returncode != 0, "the run ended before the signal; use more --seeds"
    assert list(out.iterdir()) == [], list(out.iterdir())


@pytest.mark.parametrize("url", ["sqlite://", "sqlite:///:memory:"])
def test_an_in_memory_database_is_refused_by_the_cli(run_cli, url):
    """The bad-input audit (L10): `bridge add --db sqlite://` said "added bridge" and kept
    nothing, each command being a process of its own."""
    for args in (("bridge", "add", "M", "--span", "3"), ("bridge", "list")):
        r = run_cli(*args, "--db", url)
        assert r.code == 2 and "in-memory database" in r.err and url in r.err, r.err


def _leaf_commands():
    """(command path words, click command) for every pedsense command, nested ones included."""
    import typer.main

    from pedsense.cli import app

    def walk(cmd, path):
        subs = getattr(cmd, "commands", None)
        if subs is None:
            yield path, cmd
            return
        for name, sub in sorted(subs.items()):
            yield from walk(sub, [*path, name])

    return list(walk(typer.main.get_command(app), []))


def _value_option(cmd) -> str:
    """An option of ``cmd`` that takes a value (its first)."""
    return next(p.opts[0] for p in cmd.params if getattr(p, "param_type_name", "") == "option"
                and not getattr(p, "is_flag", False) and p.opts[0] != "--help")


@pytest.mark.parametrize("args, where", [
    (("modes", "--count"), "pedsense modes --help"),                    # the bad-input audit
    (("identify", "rec.csv", "--band", "1,2,3"), "pedsense identify --help"),
    (("bridge", "add", "X", "--span"), "pedsense bridge add --help"),
    (("bridge", "--nope"), "pedsense bridge --help"),
    (("--nope",), "pedsense --help"),
])
def test_a_usage_error_points_at_its_own_commands_help(run_cli, args, where):
    from clihelpers import one_line_error

    r = run_cli(*args)
    one_line_error(r)
    assert r.err.rstrip().endswith(f"(see '{where}')"), r.err


@pytest.mark.parametrize("path, cmd", [pytest.param(p, c, id=" ".join(p))
                                       for p, c in _leaf_commands()])
def test_an_option_missing_its_value_points_at_the_commands_help(run_cli, path, cmd):
    """click raised these without a context: every one pointed at 'pedsense --help'."""
    from clihelpers import one_line_error

    opt = _value_option(cmd)
    r = run_cli(*path, opt)
    one_line_error(r, opt)
    assert r.err.rstrip().endswith(f"(see 'pedsense {' '.join(path)} --help')"), r.err


STANDING = """
[simulation]
duration_s = 2.0
[[pedestrians]]
activity = "standing"
"""


def _output_inputs(tmp_path, monkeypatch):
    """A scenario, a recording and a sweep file in ``tmp_path``, no work allowed (a command
    that gets as far as simulating, sweeping or identifying fails the test)."""
    from pathlib import Path

    import numpy as np

    import pedsense.signal
    import pedsense.simulate
    import pedsense.studies.sweep as sweep_mod
    from pedsense.recordings.pedsense_csv import write_pedsense_csv

    (tmp_path / "sc.toml").write_text(STANDING)
    t = np.arange(0, 20, 0.01)
    write_pedsense_csv(tmp_path / "rec.csv", t, [1e-3 * np.sin(2 * np.pi * 3.6 * t)])
    (tmp_path / "s.toml").write_text((Path(sweep_mod.__file__).parent
                                      / "example_sweep.toml").read_text())
    for mod, name in ((pedsense.simulate, "simulate"), (sweep_mod, "run_sweep"),
                      (pedsense.signal, "identify")):
        monkeypatch.setattr(mod, name, lambda *a, **k: pytest.fail("the work ran"))
    monkeypatch.chdir(tmp_path)


@pytest.mark.parametrize("args, option", [
    (("simulate", "sc.toml", "--out", "rv/outdir/"), "--out rv/outdir/"),   # the bad-input audit
    (("simulate", "sc.toml", "-o", "rv/outdir/"), "--out rv/outdir/"),
    (("simulate", "sc.toml", "--out=rv/outdir/"), "--out rv/outdir/"),
    (("simulate", "sc.toml", "--out", "r.csv", "--details", "rv/d.csv/"), "--details rv/d.csv/"),
    (("identify", "rec.csv", "--plot", "rv/p.png/"), "--plot rv/p.png/"),
    (("inspect", "rec.csv", "--plot", "rv/"), "--plot rv/"),
    (("sweep", "s.toml", "--out", "rv/x.csv/"), "--out rv/x.csv/"),
])
def test_an_output_file_typed_as_a_folder_is_refused_before_any_work(tmp_path, run_cli,
                                                                     monkeypatch, args, option):
    """`--out rv/outdir/` wrote a file named `outdir` (and `outdir.json`): typer drops the '/'."""
    from clihelpers import files, one_line_error

    _output_inputs(tmp_path, monkeypatch)
    before = files(tmp_path)
    one_line_error(run_cli(*args), f"{option} ends in '/', which names a folder")
    assert files(tmp_path) == before


def test_a_plot_typed_as_a_folder_is_refused_by_bridge_status(tmp_path, run_cli, db):
    from clihelpers import files, one_line_error

    before = files(tmp_path)
    one_line_error(run_cli("bridge", "status", "B", "--db", db, "--plot", f"{tmp_path}/h.png/"),
                   "--plot", "h.png/ ends in '/'")
    assert files(tmp_path) == before


@pytest.mark.skipif(not hasattr(__import__("os"), "mkfifo"), reason="needs FIFOs")
@pytest.mark.parametrize("fifo, args, fragment", [
    ("r.csv", ("simulate", "sc.toml", "--out", "r.csv"), "--out r.csv is a named pipe (FIFO)"),
    ("r.json", ("simulate", "sc.toml", "--out", "r.csv"), "the --out sidecar r.json is a named pipe (FIFO)"),
    ("d.csv", ("simulate", "sc.toml", "--details", "d.csv"), "--details d.csv is a named pipe (FIFO)"),
    ("p.png", ("identify", "rec.csv", "--plot", "p.png"), "--plot p.png is a named pipe (FIFO)"),
    ("p.png", ("inspect", "rec.csv", "--plot", "p.png"), "--plot p.png is a named pipe (FIFO)"),
    ("x.csv", ("sweep", "s.toml", "--out", "x.csv"), "--out x.csv is a named pipe (FIFO)"),
    # a folder is what reproduce's --out means: its trailing '/' is fine
    ("table3.csv", ("reproduce", "table3", "--seeds", "0", "--out", "./"),
     "table3.csv is a named pipe (FIFO), where reproduce writes a file"),
])
def test_an_output_that_is_not_a_regular_file_is_refused_and_left_alone(
        tmp_path, run_cli, monkeypatch, fifo, args, fragment):
    """`--out /dev/full` (as root) replaced the device node with a CSV: os.replace replaces
    any target. A FIFO stands in for the device."""
    import os
    import stat

    from clihelpers import files, one_line_error
    from pedsense.studies import registry

    _output_inputs(tmp_path, monkeypatch)
    monkeypatch.setattr(registry, "run_study", lambda *a, **k: pytest.fail("the study ran"))
    os.mkfifo(tmp_path / fifo)
    before = files(tmp_path)
    one_line_error(run_cli(*args), fragment)
    assert files(tmp_path) == before
    assert stat.S_ISFIFO(os.stat(tmp_path / fifo).st_mode)


@pytest.mark.skipif(not hasattr(__import__("os"), "mkfifo"), reason="needs FIFOs")
def test_bridge_status_refuses_a_fifo_plot(tmp_path, run_cli, db):
    import os
    import stat

    from clihelpers import one_line_error

    os.mkfifo(tmp_path / "h.png")
    one_line_error(run_cli("bridge", "status", "B", "--db", db, "--plot", tmp_path / "h.png"),
                   "h.png is a named pipe (FIFO)")
    assert stat.S_ISFIFO(os.stat(tmp_path / "h.png").st_mode)


@pytest.mark.skipif(not hasattr(__import__("os"), "mkfifo"), reason="needs FIFOs")
def test_staged_files_are_never_moved_onto_a_fifo(tmp_path):
    """The last line of defence, for targets only known once written (phyphox's
    <stem>_pedestrian_<i>.csv): nothing is moved, the FIFO stays."""
    import os
    import stat

    from clihelpers import files
    from pedsense.cli._files import write_staged
    from pedsense.errors import InputError

    os.mkfifo(tmp_path / "b.csv")

    def write(stage):
        for name in ("a.csv", "b.csv"):
            (stage / name).write_text("x")
        return [stage / "a.csv", stage / "b.csv"]

    with pytest.raises(InputError, match=r"b\.csv is a named pipe \(FIFO\), where --out writes"):
        write_staged([("--out", tmp_path, write)])
    assert files(tmp_path) == {"b.csv"} and stat.S_ISFIFO(os.stat(tmp_path / "b.csv").st_mode)


@pytest.mark.parametrize("args, named", [
    (("identify", "rec.csv/"), "rec.csv/ ends in '/'"),
    (("identify", "rec.csv", "--baseline", "rec.csv/"), "--baseline rec.csv/ ends in '/'"),
    (("identify", "rec.csv", "--baseline=rec.csv/"), "--baseline rec.csv/ ends in '/'"),
    (("simulate", "scenario.toml/", "--out", "o.csv"), "scenario.toml/ ends in '/'"),
    (("ingest", "rec.csv/", "--bridge", "B"), "rec.csv/ ends in '/'"),
])
def test_a_file_typed_as_a_folder_is_refused(tmp_path, run_cli, monkeypatch, args, named):
    """typer's Path dropped the trailing '/', and the file was read where the OS says 'Not a
    directory'."""
    line = _refused_in_a_folder_of_inputs(tmp_path, run_cli, monkeypatch, args)
    assert named in line and line.endswith(" is a file"), line


def test_a_folder_typed_with_a_trailing_separator_is_still_a_folder(tmp_path, run_cli,
                                                                      monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "recs").mkdir()
    r = run_cli("identify", "recs/")
    assert "ends in '/'" not in r.err, r.err
    # read as a folder: an empty one is no app export
    assert r.code == 2 and "recs: not a recognised export (empty folder" in r.err, r.err
