"""The library's messages and notes name its own parameters, the CLI's its own flags (GUIDE §2:
the library knows nothing of the command line).

The readers used to tell a Python caller of ``read_recording`` to "choose with --column" or
"force --format csv", and ``identify``'s notes to "check --activity" or use "--window". Now the
library says ``column=``, ``format='csv'``, ``activity=``, ``Recording.window(start_s, end_s)``
(a :class:`pedsense.errors.Message` holding :class:`pedsense.errors.Parameter` s), and the
CLI words the same message with its flags, still in one line. Also: a header with empty
column names made the "cannot tell which column" message list nothing, ``(, )``.
"""

from __future__ import annotations

import json
import pickle
import re
from pathlib import Path

import numpy as np
import pytest

from pedsense.errors import Message, Parameter, RecordingError
from pedsense.recordings import read_recording
from pedsense.recordings.pedsense_csv import write_pedsense_csv
from pedsense.recordings.recording import Recording
from pedsense.recordings.writers import write_phyphox_csv
from pedsense.signal import identify

#: A command-line flag as the messages wrote them: "--column", "(--activity", " --window".
FLAG = re.compile(r"(?<![\w-])--[a-z]")
EXAMPLE = Path(__file__).resolve().parent.parent / "examples" / "two-pedestrians.toml"
OXFORD = Path("oxford-step-counter")

FS = 100.0


def _signal(n: int = 3000, seed: int = 0) -> tuple[np.ndarray, list[np.ndarray]]:
    """30 s at 100 Hz: a 3.6 Hz vibration in phone noise, and a second such column."""
    t = np.arange(n) / FS
    rng = np.random.default_rng(seed)
    cols = [0.05 * np.sin(2 * np.pi * 3.6 * t + k) + 0.02 * rng.standard_normal(n)
            for k in range(2)]
    return t, cols


def _table(path: Path, header: str | None, n_cols: int = 2) -> Path:
    t, cols = _signal()
    rows = [",".join([f"{t[i]:.2f}", *(f"{c[i]:.5f}" for c in cols[:n_cols])])
            for i in range(t.size)]
    path.write_text("\n".join(([header] if header else []) + rows) + "\n")
    return path


def _two_pedestrians(path: Path) -> Path:
    t, cols = _signal()
    write_pedsense_csv(path, t, cols)
    return path


def _phyphox(path: Path) -> Path:
    t, cols = _signal()
    write_phyphox_csv(path, Recording(t, cols[0], FS))
    return path


#: name: (make the file, read_recording's arguments, the CLI's options, what the library
#: says, what the CLI says on the same file)
READ_CASES = {
    "positional": (lambda p: _table(p, None), {}, (),
                   "cannot tell which column is the acceleration (2 columns); choose with column=",
                   "cannot tell which column is the acceleration (2 columns); choose with --column"),
    "named": (lambda p: _table(p, "time_s,acc_a,acc_b"), {}, (),
              "2 are named as one (acc_a, acc_b); choose with column=",
              "2 are named as one (acc_a, acc_b); choose with --column"),
    "column-shape": (lambda p: _table(p, "time_s,acc_a,acc_b"), {"column": "acc_a,acc_b"},
                     ("--column", "acc_a,acc_b"),
                     "column= takes one vertical column or three axes, got 'acc_a,acc_b'",
                     "--column takes one vertical column or three axes, got 'acc_a,acc_b'"),
    "pedestrians": (_two_pedestrians, {}, (),
                    "several pedestrian columns (pedestrian_1_acceleration_mps2, "
                    "pedestrian_2_acceleration_mps2); choose one with column=",
                    "; choose one with --column"),
    "app-export-column": (_phyphox, {"column": "x"}, ("--column", "x"),
                          "column= applies to pedsense and generic CSV files, not to phyphox "
                          "exports (their axes are found from the headers; force format='csv' "
                          "to pick columns yourself)",
                          ": --column applies to pedsense and generic CSV files, not to phyphox "
                          "exports (their axes are found from the headers; force --format csv "
                          "to pick columns yourself)"),
    "xlsx-forced": (lambda p: _table(p, "time_s,acc_z", 1), {"format": "xlsx"},
                    ("--format", "xlsx"),
                    "(an xlsx file is a zip archive, this one is not); a text table is read "
                    "with format='auto'",
                    "a text table is read with --format auto"),
}


@pytest.mark.parametrize("case", sorted(READ_CASES))
def test_reader_messages_name_the_parameter_and_the_cli_its_flag(tmp_path, run_cli, case):
    make, kwargs, options, library, cli = READ_CASES[case]
    p = make(tmp_path / "rec.csv")
    with pytest.raises(RecordingError) as info:
        read_recording(p, **kwargs)
    msg = str(info.value)
    assert library in msg and msg.startswith(str(p)), msg
    assert not FLAG.search(msg), msg
    res = run_cli("inspect", p, *options)
    assert res.code == 2 and "Traceback" not in res.err, res.err
    (line,) = res.err.strip().splitlines()
    assert line.startswith(f"error: {p}") and cli in line, line
    # the CLI says what the library says, only with its flags for the parameters
    assert line == "error: " + info.value.worded({"column": "--column", "format": "--format"})


def test_a_baseline_is_told_its_own_flag(tmp_path, run_cli):
    """``identify --baseline`` reads the baseline with ``--baseline-column``: the advice to
    choose a column names that flag, in the error and in a reader's note."""
    main = _two_pedestrians(tmp_path / "main.csv")
    base = _table(tmp_path / "base.csv", "time_s,acc_a,acc_b")
    res = run_cli("identify", main, "--column", "1", "--baseline", base)
    assert res.code == 2 and len(res.err.strip().splitlines()) == 1, res.err
    assert res.err.strip().endswith("choose with --baseline-column"), res.err
    noted = tmp_path / "noted.csv"
    t, (a, _) = _signal()
    noted.write_text("time_s,pedestrian_1_position_m,bridge_acceleration_mps2\n" + "".join(
        f"{t[i]:.2f},{9.9 + 0.001 * i:.4f},{a[i]:.5f}\n" for i in range(t.size)))
    res = run_cli("identify", main, "--column", "1", "--baseline", noted, "--json")
    assert res.code == 0, res.err
    (note,) = [n for n in json.loads(res.out)["notes"] if n.startswith("baseline: read ")]
    assert note.endswith("(choose others with --baseline-column)"), note
    res = run_cli("identify", noted, "--json")
    assert res.code == 0, res.err
    (note,) = [n for n in json.loads(res.out)["notes"] if n.startswith("read ")]
    assert note.endswith("left out: pedestrian_1_position_m (choose others with --column)"), note
    (lib,) = read_recording(noted).metadata["notes"]
    assert lib.endswith("left out: pedestrian_1_position_m (choose others with column=)"), lib


def test_the_cli_words_the_parameter_not_text_that_looks_like_one(tmp_path, run_cli):
    """The message is structured (a Message of text and Parameters), not rewritten: a path
    holding ``column=`` stays as it is."""
    folder = tmp_path / "column=3"
    folder.mkdir()
    p = _table(folder / "format='csv'.csv", "time_s,acc_a,acc_b")
    with pytest.raises(RecordingError) as info:
        read_recording(p)
    msg = info.value.args[0]
    assert isinstance(msg, Message) and Parameter("column") in msg.parts
    res = run_cli("inspect", p)
    assert res.err.strip() == (f"error: {p}: cannot tell which column is the acceleration: 2 are "
                               "named as one (acc_a, acc_b); choose with --column"), res.err
    # across processes (ingest's workers) the structure is kept
    back = pickle.loads(pickle.dumps(info.value))
    assert str(back) == str(info.value) and back.worded({"column": "-c"}).endswith("with -c")


# -- the "(, )" bug ---------------------------------------------------------------------------


@pytest.mark.parametrize("header,says", [
    ("time_s,,", "cannot tell which column is the acceleration (column 2, column 3); "),
    ("time_s,value,", "cannot tell which column is the acceleration (value, column 3); "),
    ("time_s,,,force_N", "none is named as one (column 2, column 3 say nothing); not an "
                         "acceleration by name: force_N; "),
])
def test_columns_without_a_name_are_listed_by_their_number(tmp_path, run_cli, header, says):
    """Before: ``(, )``, ``(value, )`` and ``(,  say nothing)``: a column with an empty name was
    listed as nothing. Now it is listed as ``column N``, the number ``column=`` takes."""
    n_cols = header.count(",")
    t, cols = _signal()
    rows = [",".join([f"{t[i]:.2f}", *(f"{cols[k % 2][i]:.5f}" for k in range(n_cols))])
            for i in range(t.size)]
    p = tmp_path / "blank.csv"
    p.write_text("\n".join([header, *rows]) + "\n")
    with pytest.raises(RecordingError) as info:
        read_recording(p)
    msg = str(info.value)
    assert says in msg and "(, " not in msg and ", )" not in msg and ",  " not in msg, msg
    assert msg.endswith("choose with column="), msg
    res = run_cli("inspect", p)
    assert res.code == 2 and says in res.err and res.err.strip().endswith("choose with --column")
    # "column 3" is what column="3" reads: the file's third column (cols[1])
    rec = read_recording(p, column="3")
    assert rec.metadata["columns"]["acceleration"] == [""]
    np.testing.assert_allclose(rec.acceleration_mps2, np.round(cols[1], 5), atol=1e-9)


# -- identify's notes -------------------------------------------------------------------------


def _mixed(tmp_path: Path, recordings_dir: Path) -> Path:
    """A real hand-held walk (12 s), then a still phone on a vibrating deck (30 s: a 3.6 Hz
    line in sensor noise), then the walk again (8 s): a standing record between two walks."""
    w = read_recording(recordings_dir / OXFORD / "validation" / "user1_hand_1506421989895.csv")
    n = int(30 * FS)
    t = np.arange(n) / FS
    still = 0.02 * np.random.default_rng(0).standard_normal(n) + 0.05 * np.sin(2 * np.pi * 3.6 * t)
    a = np.concatenate([w.acceleration_mps2[2000:3200], still, w.acceleration_mps2[6000:6800]])
    p = tmp_path / "walk-stand-walk.csv"
    write_pedsense_csv(p, np.arange(a.size) / FS, [a])
    return p


def _simulated(tmp_path: Path, run_cli) -> Path:
    """``examples/two-pedestrians.toml``: a person standing at 9.9 m while another walks by;
    the pedsense CSV (and its sidecar holding the truth) that ``pedsense simulate`` writes."""
    p = tmp_path / "two.csv"
    assert run_cli("simulate", EXAMPLE, "--out", p).code == 0
    return p


def _walk(tmp_path: Path, recordings_dir: Path, start: int, stop: int) -> Path:
    """Samples ``start:stop`` of a real hand-held walk, as a pedsense CSV at 100 Hz."""
    w = read_recording(recordings_dir / OXFORD / "validation" / "user1_hand_1506421989895.csv")
    a = w.acceleration_mps2[start:stop]
    p = tmp_path / f"walk-{start}-{stop}.csv"
    write_pedsense_csv(p, np.arange(a.size) / FS, [a])
    return p


#: name: (the file, identify's arguments, the CLI's options, [(what a note of the library
#: says, what the CLI's note says on the same file)])
NOTE_CASES = {
    "no-still-part": (
        lambda tmp, rd, cli: rd / OXFORD / "optimisation" / "Samsung_Carmelo_Hard_FrontPocket_1"
        / "accelerometer.csv", {"activity": "standing"}, ("--activity", "standing"),
        [("the spectrum holds that motion (check activity=, or choose the still part with "
          "Recording.window(start_s, end_s))",
          "the spectrum holds that motion (check --activity, or choose the still part with "
          "--window)"),
         ("its lines are labelled pacing (check activity=)",
          "its lines are labelled pacing (check --activity)")]),
    "stride-lines": (
        lambda tmp, rd, cli: rd / OXFORD / "validation" / "user2_frontpocket_1506422217391.csv",
        {"activity": "standing"}, ("--activity", "standing"),
        [("the phone itself was probably walking (check activity=); its lines are labelled "
          "pacing", "the phone itself was probably walking (check --activity); its lines are "
          "labelled pacing")]),
    "still-part": (
        lambda tmp, rd, cli: _mixed(tmp, rd), {"activity": "standing"}, ("--activity", "standing"),
        [("(walking on or off the span; Recording.window(start_s, end_s) chooses another part)",
          "(walking on or off the span; --window chooses another part)")]),
    "blind-mixed": (
        lambda tmp, rd, cli: _mixed(tmp, rd), {}, (),
        [("if it was held by someone standing on the span then, activity='standing' analyses "
          "that part alone", "if it was held by someone standing on the span then, --activity "
          "standing analyses that part alone")]),
    # the hints taken from the sidecar are identify's parameters (the example's standing
    # person: 60 kg at 9.9 m of the 33 m, 224 kg/m span), the CLI's flags: it said
    # "activity=standing, span_m=33.0, ..." to the CLI's user
    "metadata": (
        lambda tmp, rd, cli: _simulated(tmp, cli), {}, (),
        [("hints from the recording's metadata: activity='standing', span_m=33.0, "
          "pedestrian_mass_kg=60.0, position_m=9.9, bridge_mass_per_length_kgm=224.0 (a "
          "simulated record's sidecar holds its truth; use_metadata=False runs blind)",
          "hints from the recording's metadata: --activity standing, --span 33.0, "
          "--pedestrian-mass 60.0, --position 9.9, --bridge-mass-per-length 224.0 (a "
          "simulated record's sidecar holds its truth; --no-metadata runs blind)")]),
    "passer-by": (
        lambda tmp, rd, cli: _simulated(tmp, cli), {"use_metadata": False}, ("--no-metadata",),
        [("say which it was (activity='walking', 'standing' or 'deck')",
          "say which it was (--activity walking, standing or deck)")]),
    # the hints step 10 needs: the note said "missing span_m, bridge_mass_per_length_kgm" to
    # the CLI's user too, who gives --span and --bridge-mass-per-length
    "no-empty-bridge": (
        lambda tmp, rd, cli: _simulated(tmp, cli), {"use_metadata": False, "activity": "standing"},
        ("--no-metadata", "--activity", "standing"),
        [("no empty-bridge estimate: missing span_m= and bridge_mass_per_length_kgm=",
          "no empty-bridge estimate: missing --span and --bridge-mass-per-length")]),
    "no-bridge-mass": (
        lambda tmp, rd, cli: _simulated(tmp, cli),
        {"use_metadata": False, "activity": "standing", "span_m": 33.0},
        ("--no-metadata", "--activity", "standing", "--span", "33"),
        [("no empty-bridge estimate: missing bridge_mass_per_length_kgm=",
          "no empty-bridge estimate: missing --bridge-mass-per-length")]),
    # the crowd layer: the library names its functions, the CLI its commands (the notes said
    # "(pedsense ingest, bridge status)" to a Python caller)
    "walk-no-mode": (
        lambda tmp, rd, cli: _walk(tmp, rd, 2000, 4000), {}, (),
        [("or many crossings combined (pedsense.crowd.ingest_paths, bridge_status), can show it",
          "or many crossings combined (pedsense ingest, bridge status), can show it")]),
    "own-gait-modes": (
        lambda tmp, rd, cli: _walk(tmp, rd, 2000, 5000), {}, (),
        [("a record made standing, or many crossings combined (pedsense.crowd.ingest_paths, "
          "bridge_status), can show the bridge", "a record made standing, or many crossings "
          "combined (pedsense ingest, bridge status), can show the bridge")]),
}


@pytest.mark.parametrize("case", sorted(NOTE_CASES))
def test_identify_notes_name_the_parameter_and_the_cli_its_flag(tmp_path, run_cli,
                                                                 recordings_dir, case):
    make, kwargs, options, says = NOTE_CASES[case]
    p = make(tmp_path, recordings_dir, run_cli)
    # the simulated file holds two pedestrians: the one standing is column 1
    column = ("1",) if p.name == "two.csv" else ()
    notes = identify(read_recording(p, column=column[0] if column else None), **kwargs).notes
    assert not any(FLAG.search(n) for n in notes), notes
    res = run_cli("identify", p, *(("--column", *column) if column else ()), *options, "--json")
    assert res.code == 0, res.err
    printed = json.loads(res.out)["notes"]
    for library, cli in says:
        (note,) = [n for n in notes if library in n]
        (line,) = [n for n in printed if cli in n]
        assert isinstance(note, Message), note
        # the same note, with the flags for what the library called by its name
        assert line == note.replace(library, cli), (line, note)
    for n in printed:
        assert "Recording.window(" not in n and "use_metadata=" not in n, n
        assert not re.search(r"activity='|check activity=|_kgm=|span_m=|pedsense\.crowd", n), n
    assert not any("pedsense ingest" in n or "bridge status" in n for n in notes), notes


# -- commands with no option that picks a column ----------------------------------------------

#: What ``ingest`` and ``simulate --gait-baseline`` say for ``column=``, which neither can pass
#: (a file is read as it is): the header names the generic reader takes by itself.
BY_HEADER = "a header naming it 'vertical', or three axes x, y and z"


def _with_header(path: Path, header: str) -> Path:
    """The same table with ``header`` as its first line (replacing one that names columns)."""
    lines = path.read_text().splitlines()
    if not lines[0][:1].isdigit():
        lines = lines[1:]
    path.write_text("\n".join([header, *lines]) + "\n")
    return path


@pytest.mark.parametrize("header,fixed,says", [
    ("time_s,acc_a,acc_b", "time_s,vertical,acc_b",
     "cannot tell which column is the acceleration: 2 are named as one (acc_a, acc_b); "),
    (None, "time,vertical,b", "cannot tell which column is the acceleration (2 columns); "),
])
def test_ingest_says_how_to_choose_a_column_without_column(tmp_path, run_cli, db, header, fixed,
                                                          says):
    """``pedsense ingest`` (and ``ingest_paths``) has no ``--column`` (``column=``), yet told
    the user "choose with column=; nothing stored (use --skip-bad ...)". It says what it can
    honour, the file's header; a file given that header is stored."""
    from pedsense.crowd.pipeline import UnreadableFilesError, ingest_paths
    from pedsense.store import Store

    p = _table(tmp_path / "rec.csv", header)
    res = run_cli("ingest", p, "--bridge", "B", "--db", db, "--quick", "-q")
    assert res.code == 2 and "Traceback" not in res.err, res.err
    (line,) = res.err.strip().splitlines()
    assert line == (f"error: {p}: {says}choose with {BY_HEADER}; nothing stored (use --skip-bad "
                    "to store the rest)"), line
    with Store(db, raw_dir=tmp_path / "raw", durable=False) as store:
        with pytest.raises(UnreadableFilesError) as info:
            ingest_paths(store, "B", [p])
    assert str(info.value) == (f"{p}: {says}choose with {BY_HEADER}; nothing stored "
                               "(skip_bad=True stores the rest)"), str(info.value)
    # the advice is one the user can follow: with that header the file is read and stored
    _with_header(p, fixed)
    assert read_recording(p).metadata["columns"]["acceleration"] == ["vertical"]
    res = run_cli("ingest", p, "--bridge", "B", "--db", db, "--quick", "-q")
    assert res.code == 0 and res.out.startswith("1 stored, 0 already ingested, 0 failed"), res


def test_ingest_notes_say_how_to_choose_other_columns(tmp_path, run_cli, db):
    """The reader's note on a column left out said "(choose others with column=)" in ingest's
    output and in the store's reader_notes."""
    p = _table(tmp_path / "rec.csv", "time_s,acc_z,force_N")
    res = run_cli("ingest", p, "--bridge", "B", "--db", db, "--quick")
    assert res.code == 0, res.err
    (note,) = [n for n in res.out.splitlines() if ": note: read " in n]
    assert note == (f"{p}: note: read acc_z as the vertical acceleration (one axis: the only "
                    f"column named as an acceleration); left out: force_N (choose others with "
                    f"{BY_HEADER})"), note


def test_a_gait_baseline_is_told_how_to_choose_its_column(tmp_path, run_cli, recordings_dir):
    """``simulate --gait-baseline`` has no option that picks the baseline's column (the
    library's ``simulate_with_baseline`` reads the file as it is), yet said "choose with
    column=". It names the header; a real walk given that header is used."""
    w = read_recording(recordings_dir / OXFORD / "validation" / "user1_hand_1506421989895.csv")
    a = w.acceleration_mps2[2000:8000]  # 60 s of a hand-held walk
    base = tmp_path / "walk.csv"
    base.write_text("time_s,acc_a,acc_b\n" + "".join(
        f"{i / FS:.2f},{a[i]:.5f},{0.5 * a[i]:.5f}\n" for i in range(a.size)))
    out = tmp_path / "sim.csv"
    res = run_cli("simulate", EXAMPLE, "--gait-baseline", base, "--out", out)
    assert res.code == 2 and not out.exists(), res
    (line,) = res.err.strip().splitlines()
    assert line == (f"error: {base}: cannot tell which column is the acceleration: 2 are named "
                    f"as one (acc_a, acc_b); choose with {BY_HEADER}"), line
    _with_header(base, "time_s,vertical,acc_b")
    res = run_cli("simulate", EXAMPLE, "--gait-baseline", base, "--out", out)
    assert res.code == 0 and out.exists(), res.err


def test_simulate_with_baseline_takes_the_column_its_message_names(tmp_path, recordings_dir):
    """The library's ``simulate_with_baseline`` said "choose with column=" and had no
    ``column``; it passes one to the reader now."""
    from pedsense.errors import InputError
    from pedsense.simulate import Scenario
    from pedsense.studies.gait_baseline import simulate_with_baseline

    w = read_recording(recordings_dir / OXFORD / "validation" / "user1_hand_1506421989895.csv")
    a = w.acceleration_mps2[2000:8000]
    base = tmp_path / "walk.csv"
    base.write_text("time_s,acc_a,acc_b\n" + "".join(
        f"{i / FS:.2f},{a[i]:.5f},{0.5 * a[i]:.5f}\n" for i in range(a.size)))
    sc = Scenario.from_dict({"pedestrians": [{"activity": "walking", "gait": "normal"}]})
    with pytest.raises(InputError, match="choose with column="):
        simulate_with_baseline(sc, base)
    _, recs, extra = simulate_with_baseline(sc, base, column="acc_a")
    assert extra["gait_baseline"]["pacing_hz"] > 1.0 and recs[0].duration_s > 10


# -- identify's hints out of range --------------------------------------------------------------


@pytest.mark.parametrize("flag,value,parameter,says", [
    ("--span", "0.1", "span_m", "must be between 1 and 5000 m, got 0.1"),
    ("--speed", "100", "speed_mps", "must be between 0.1 and 12 m/s, got 100.0"),
    ("--pedestrian-mass", "1000", "pedestrian_mass_kg", "must be between 20 and 250 kg, got 1000.0"),
    ("--bridge-mass-per-length", "0", "bridge_mass_per_length_kgm",
     "must be between 1 and 1e+06 kg/m, got 0.0"),
])
def test_identify_names_the_flag_of_a_hint_out_of_range(tmp_path, run_cli, flag, value,
                                                        parameter, says):
    """``identify --span 0.1`` said "span_m must be between 1 and 5000 m" (the ranges of
    docs/identification.md: span 1-5 000 m, speed 0.1-12 m/s, body mass 20-250 kg, mass per
    length 1-10^6 kg/m); the library still names its parameter."""
    from pedsense.errors import InputError

    p = _table(tmp_path / "rec.csv", "time_s,acc_z", 1)
    res = run_cli("identify", p, flag, value)
    assert res.code == 2 and res.err.strip() == f"error: {flag} {says}", res.err
    with pytest.raises(InputError, match=f"^{re.escape(f'{parameter} {says}')}$"):
        identify(read_recording(p), **{parameter: float(value)})
