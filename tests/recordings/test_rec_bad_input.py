"""Malformed and unsupported inputs: one line on stderr naming the file, exit code 2, no traceback."""

from __future__ import annotations

import zipfile

import numpy as np
import pytest
from recfixtures import generic_csv, phyphox_table, sensor_logger_files, walk, write_folder


def _good_rows(n: int = 500, rate: float = 100.0) -> list[str]:
    w = walk(duration_s=n / rate, rate_hz=rate)
    return generic_csv(w, "s", header=True).splitlines()


def _spreadsheet_resave(path):
    w = walk(duration_s=10, rate_hz=100.0)
    lines = ["time (s),ax,ay,az"]
    for t, (x, y, z) in zip(w.time_s, w.total_mps2, strict=True):
        lines.append(f"{round(t, 1):.1f},{x:.5f},{y:.5f},{z:.5f}")  # clock rounded to 0.1 s
    path.write_text("\n".join(lines) + "\n")


def _nonmonotonic(path):
    rows = _good_rows()
    body = rows[1:]
    rng = np.random.default_rng(1)
    rng.shuffle(body)
    path.write_text("\n".join([rows[0], *body]) + "\n")


def _clock_reset(path):
    rows = _good_rows(1000)
    body = rows[1:]
    half = len(body) // 2
    # a second recording appended: the clock restarts from zero
    path.write_text("\n".join([rows[0], *body[:half], *body[:half]]) + "\n")


def _nans(path):
    rows = _good_rows()
    parts = rows[100].split(",")
    parts[2] = "NaN"
    rows[100] = ",".join(parts)
    path.write_text("\n".join(rows) + "\n")


def _blank_cell(path):
    rows = _good_rows()
    parts = rows[200].split(",")
    parts[1] = ""
    rows[200] = ",".join(parts)
    path.write_text("\n".join(rows) + "\n")


CASES = {
    "empty": (lambda p: p.write_bytes(b""), "empty"),
    "whitespace-only": (lambda p: p.write_text("\n\n   \n"), "empty"),
    "binary-junk": (lambda p: p.write_bytes(bytes(range(256)) * 40), "binary"),
    "wrong-columns": (lambda p: p.write_text("name,colour\nbob,red\nann,blue\n"),
                      "no numeric acceleration column"),
    # prose fails the CSV parser ("rows have more fields than the header"); the error says
    # what the file plainly is instead, as probe.not_a_recording does for ingest
    "text-only": (lambda p: p.write_text("hello world\nthis is not data\n"), "no table of numbers"),
    "prose-with-commas": (lambda p: p.write_text("Dear reader,\nthis is a letter, not a "
                                                 "recording, with commas, see.\nYours, me\n"),
                          "no table of numbers"),
    "nans": (_nans, "NaN"),
    "blank-cell": (_blank_cell, "missing"),
    "single-row": (lambda p: p.write_text("time (s),ax,ay,az\n0.0,0.1,0.2,9.8\n"), "usable"),
    "header-only": (lambda p: p.write_text("time (s),ax,ay,az\n"), "no data rows"),
    "non-monotonic": (_nonmonotonic, "not monotonic"),
    "clock-reset": (_clock_reset, "not monotonic"),
    "spreadsheet-resave": (_spreadsheet_resave, "precision destroyed"),
    "two-acceleration-columns": (
        lambda p: p.write_text(
            "\n".join(f"{i * 0.01:.2f},{np.sin(i):.4f},{np.cos(i):.4f}" for i in range(300)) + "\n"
        ),
        "--column",
    ),
    "constant-time": (
        lambda p: p.write_text("\n".join(f"5,{np.sin(i):.4f}" for i in range(300)) + "\n"),
        "time column does not advance",
    ),
    "no-gravity-in-total": (
        lambda p: p.write_text(
            phyphox_table(
                np.arange(300) / 100, np.full((300, 3), 0.01) + np.arange(300)[:, None] * 1e-5
            )
        ),
        "gravity",
    ),
    "ragged-rows": (lambda p: p.write_text("t,x,y,z\n0,1,2,3\n0.01,1,2,3,4,5\n0.02,1,2\n"),
                    "cannot parse the table"),
}


@pytest.mark.parametrize("case", sorted(CASES))
def test_bad_file_gives_one_line_and_exit_2(tmp_path, run_cli, case):
    make, needle = CASES[case]
    p = tmp_path / f"bad_{case}.csv"
    make(p)
    res = run_cli("inspect", p)
    assert res.code == 2, (res.code, res.out, res.err)
    lines = res.err.strip().splitlines()
    assert len(lines) == 1, res.err
    assert str(p) in lines[0]
    assert "Traceback" not in res.err
    assert needle.lower() in lines[0].lower(), lines[0]


def test_missing_file(tmp_path, run_cli):
    p = tmp_path / "nowhere.csv"
    res = run_cli("inspect", p)
    assert res.code == 2
    assert str(p) in res.err and "no such file" in res.err


def test_unknown_format(tmp_path, run_cli):
    p = tmp_path / "a.csv"
    p.write_text("\n".join(_good_rows()) + "\n")
    res = run_cli("inspect", p, "--format", "garmin")
    assert res.code == 2 and "unknown format" in res.err and len(res.err.strip().splitlines()) == 1


@pytest.mark.parametrize("fmt, says", [
    ("phyphox", "no x/y/z acceleration columns (header: time (s), ax (m/s^2)"),
    ("sensor-logger", "no numeric 'time' or 'seconds_elapsed' column"),
    ("pedsense-csv", "not a pedsense simulation CSV (header 'time (s),ax (m/s^2)"),
    ("xlsx", "not an xlsx workbook (an xlsx file is a zip archive"),
])
def test_forcing_wrong_format(tmp_path, run_cli, fmt, says):
    """A generic CSV forced through another reader: that reader says what it missed."""
    p = tmp_path / "a.csv"
    p.write_text("\n".join(_good_rows()) + "\n")
    res = run_cli("inspect", p, "--format", fmt)
    assert res.code == 2, fmt
    assert str(p) in res.err and len(res.err.strip().splitlines()) == 1, (fmt, res.err)
    assert says in res.err, res.err


def test_empty_folder_and_unrelated_zip(tmp_path, run_cli):
    d = tmp_path / "empty_export"
    d.mkdir()
    res = run_cli("inspect", d)
    assert res.code == 2 and str(d) in res.err
    assert "not a recognised export (empty folder" in res.err, res.err
    z = tmp_path / "photos.zip"
    with zipfile.ZipFile(z, "w") as zf:
        zf.writestr("a.jpg", b"\xff\xd8\xff")
        zf.writestr("b.jpg", b"\xff\xd8\xff")
    res = run_cli("inspect", z)
    assert res.code == 2 and str(z) in res.err
    assert "not a recognised export (no CSV files and 2 other files" in res.err, res.err


def test_damaged_zip(tmp_path, run_cli):
    """200 zeroed bytes in the middle of the accelerometer member's compressed data: that
    member cannot be read, which is one line naming it (the test accepted exit 0 too, with
    the damage wherever a third of the file fell)."""
    w = walk(duration_s=5)
    z = tmp_path / "export.zip"
    with zipfile.ZipFile(z, "w", compression=zipfile.ZIP_DEFLATED) as zf:
        for name, text in sensor_logger_files(w).items():
            zf.writestr(name, text)
    with zipfile.ZipFile(z) as zf:
        info = zf.getinfo("TotalAcceleration.csv")
    raw = bytearray(z.read_bytes())
    # the member's data follows its 30-byte local header, name and extra field
    start = info.header_offset + 30 + len(info.filename) + len(info.extra)
    assert info.compress_size > 1000
    mid = start + info.compress_size // 2
    raw[mid : mid + 200] = b"\x00" * 200
    z.write_bytes(bytes(raw))
    res = run_cli("inspect", z)
    assert res.code == 2, (res.out, res.err)
    assert len(res.err.strip().splitlines()) == 1, res.err
    assert f"{z}:TotalAcceleration.csv: cannot read" in res.err, res.err


def test_sensor_logger_folder_without_accelerometer(tmp_path, run_cli):
    w = walk(duration_s=5)
    files = {
        k: v for k, v in sensor_logger_files(w).items() if k in ("Gravity.csv", "Metadata.csv")
    }
    d = write_folder(tmp_path / "export", files)
    res = run_cli("inspect", d, "--format", "sensor-logger")
    assert res.code == 2 and str(d) in res.err
    assert "no Accelerometer.csv or TotalAcceleration.csv in the export" in res.err, res.err


def test_bad_json(tmp_path, run_cli):
    p = tmp_path / "export.json"
    p.write_text('[{"sensor": "Accelerometer", "time": "12", "x": "oops"')
    res = run_cli("inspect", p)
    assert res.code == 2 and str(p) in res.err and len(res.err.strip().splitlines()) == 1
    assert "not valid JSON" in res.err, res.err


def test_band_above_nyquist_is_refused(tmp_path):
    """A 50 Hz recording asked for a 40 Hz band: nothing above 25 Hz can be trusted."""
    from pedsense.errors import RecordingError
    from pedsense.recordings import read_recording, require_bandwidth

    w = walk(duration_s=10, rate_hz=50.0)
    p = tmp_path / "fifty.csv"
    p.write_text(generic_csv(w))
    rec = read_recording(p)
    require_bandwidth(rec, 20.0)
    with pytest.raises(RecordingError, match=r"fifty\.csv.*50 Hz.*25 Hz.*40 Hz"):
        require_bandwidth(rec, 40.0)


@pytest.mark.parametrize("files, says", [
    ({"readme.txt": "hi\n"}, "no CSV files and 1 other file"),
    ({"a.csv": "t,a\n", "b.csv": "t,a\n", "notes.txt": "x\n", "c.png": "x"},
     "2 CSV files and 2 other files"),
    ({"one.csv": "t,a\n"}, "1 CSV file;"),
    ({}, "empty folder"),
])
def test_unrecognised_folder_counts_what_it_holds(tmp_path, run_cli, files, says):
    """A folder that is no export says what is in it: a .txt file is not a CSV file."""
    d = tmp_path / "stuff"
    d.mkdir()
    for name, text in files.items():
        (d / name).write_text(text)
    res = run_cli("inspect", d)
    assert res.code == 2 and res.err.startswith("error: ") and len(res.err.splitlines()) == 1
    assert "not a recognised export" in res.err and says in res.err, res.err
