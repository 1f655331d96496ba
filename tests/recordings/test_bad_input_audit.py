"""Findings of the bad-input audit (M4, L2, L3, L4, L7, L12) that were fixed afterwards.

* M4: a gravity or orientation stream that does not cover the accelerometer's span is not
  used; the vertical falls back (low-pass estimate, labelled approximate) with a note.
* L2: a pedsense CSV sampled outside 5 Hz - 5 kHz is refused, naming the file and the rate.
* L3: a broken phyphox clock (meta/time.csv) is ignored with a note saying what is wrong.
* L4: a pedsense CSV (or its sidecar) starting with a UTF-8 byte-order mark is read.
* L7: a table too wide for its header to be sniffed says so, not "more fields than the header".
* L12: a FIFO, device or socket given as a recording (or as a sidecar) is refused, unopened.
"""

from __future__ import annotations

import json
import os
import socket
import subprocess
import sys
import zipfile

import numpy as np
import pytest
from recfixtures import (
    phyphox_table,
    phyphox_workbook,
    phyphox_zip,
    sensor_logger_files,
    walk,
    write_zip,
)

from clihelpers import one_error_line
from pedsense.errors import RecordingError
from pedsense.recordings import read_recording
from pedsense.recordings.bundle import Bundle
from pedsense.recordings.io import detect_format, read_recordings
from pedsense.recordings.pedsense_csv import looks_like_pedsense_csv, write_pedsense_csv
from pedsense.recordings.vertical import METHOD_GRAVITY, METHOD_LOWPASS, METHOD_QUATERNION


def _notes(rec) -> list[str]:
    return list(rec.metadata.get("notes") or [])


# ---------------------------------------------------------------- M4: auxiliary stream coverage


def _keep_rows(text: str, keep) -> str:
    """A Sensor Logger CSV with only the data rows whose seconds_elapsed passes ``keep``."""
    lines = text.splitlines()
    body = [ln for ln in lines[1:] if keep(float(ln.split(",")[1]))]
    return "\n".join([lines[0], *body]) + "\n"


def _first_rows(text: str, n: int) -> str:
    lines = text.splitlines()
    return "\n".join(lines[: n + 1]) + "\n"


def _sl_zip(tmp_path, name, streams, edit=None, **kw):
    w = walk(duration_s=20, sway_rad=0.35)
    files = sensor_logger_files(w, streams=streams, **kw)
    for member, fn in (edit or {}).items():
        files[member] = fn(files[member])
    return write_zip(tmp_path / name, files), w


def test_two_rows_of_gravity_fall_back_to_the_lowpass_with_a_note(tmp_path, run_cli):
    """The audit's ph/sway_grav2.zip: 0.02 s of gravity was held over a 20 s walk, 'exact'."""
    z, _ = _sl_zip(tmp_path, "g2.zip", ("TotalAcceleration", "Gravity"),
                   {"Gravity.csv": lambda s: _first_rows(s, 2)})
    rec = read_recording(z)
    assert rec.metadata["vertical_method"] == METHOD_LOWPASS
    assert rec.metadata["vertical_approximate"] is True
    (note,) = _notes(rec)
    assert "Gravity.csv" in note and "does not cover" in note and "low-pass" in note
    res = run_cli("inspect", z, "--json")
    assert res.code == 0, res.err
    report = json.loads(res.out)
    assert report["vertical_approximate"] is True
    assert any("Gravity.csv" in n for n in report["notes"])


def test_gravity_that_stops_half_way_is_not_held_over_the_rest(tmp_path):
    z, _ = _sl_zip(tmp_path, "half.zip", ("TotalAcceleration", "Gravity"),
                   {"Gravity.csv": lambda s: _keep_rows(s, lambda t: t < 10.0)})
    rec = read_recording(z)
    assert rec.metadata["vertical_method"] == METHOD_LOWPASS
    assert "does not cover" in _notes(rec)[0]


def test_gravity_with_a_long_hole_inside_is_not_used(tmp_path):
    z, _ = _sl_zip(tmp_path, "hole.zip", ("TotalAcceleration", "Gravity"),
                   {"Gravity.csv": lambda s: _keep_rows(s, lambda t: not 5.0 < t < 15.0)})
    rec = read_recording(z)
    assert rec.metadata["vertical_method"] == METHOD_LOWPASS
    assert "within 1 s" in _notes(rec)[0]


def test_slow_gravity_stream_is_not_used(tmp_path):
    """1 Hz of gravity cannot follow a phone rocking at the pacing rate."""
    z, _ = _sl_zip(tmp_path, "slow.zip", ("TotalAcceleration", "Gravity"),
                   gravity_rate_divisor=100)
    rec = read_recording(z)
    assert rec.metadata["vertical_method"] == METHOD_LOWPASS
    assert "sampled at only 1 Hz" in _notes(rec)[0]


def test_short_orientation_stream_falls_back_to_the_lowpass(tmp_path):
    z, _ = _sl_zip(tmp_path, "q2.zip", ("TotalAcceleration", "Orientation"),
                   {"Orientation.csv": lambda s: _first_rows(s, 2)})
    rec = read_recording(z)
    assert rec.metadata["vertical_method"] == METHOD_LOWPASS
    assert rec.metadata["vertical_approximate"] is True
    (note,) = _notes(rec)
    assert "Orientation.csv" in note and "orientation stream" in note


def test_short_gravity_with_a_full_orientation_stream_uses_the_orientation(tmp_path):
    z, w = _sl_zip(tmp_path, "g2q.zip", ("TotalAcceleration", "Gravity", "Orientation"),
                   {"Gravity.csv": lambda s: _first_rows(s, 2)})
    rec = read_recording(z)
    assert rec.metadata["vertical_method"] == METHOD_QUATERNION
    assert rec.metadata["vertical_approximate"] is False
    (note,) = _notes(rec)
    assert "Gravity.csv" in note and "orientation quaternion" in note


def test_full_gravity_stream_is_still_used_without_a_note(tmp_path):
    z, w = _sl_zip(tmp_path, "ok.zip", ("TotalAcceleration", "Gravity"))
    rec = read_recording(z)
    assert rec.metadata["vertical_method"] == METHOD_GRAVITY
    assert _notes(rec) == []


def test_phyphox_gravity_member_that_covers_too_little_is_not_used(tmp_path):
    w = walk(duration_s=12, sway_rad=0.3)
    z = tmp_path / "multi.zip"
    with zipfile.ZipFile(z, "w") as zf:
        zf.writestr("Accelerometer.csv", phyphox_table(w.time_s, w.total_mps2, kind="multi"))
        zf.writestr("Gravity.csv", phyphox_table(w.time_s[:2], w.gravity_mps2[:2], kind="multi"))
        zf.writestr("meta/device.csv", '"property","value"\n"deviceModel","SM-G991B"\n')
    rec = read_recording(z)
    assert rec.metadata["vertical_method"] == METHOD_LOWPASS
    (note,) = _notes(rec)
    assert "multi.zip:Gravity.csv" in note and "does not cover" in note


def test_phyphox_gravity_member_in_ms_is_read_on_the_same_clock(tmp_path):
    """Time (ms) in both members: the gravity member's clock is scaled to seconds too."""
    w = walk(duration_s=12, sway_rad=0.3)

    def in_ms(t, xyz):
        return phyphox_table(t * 1000.0, xyz, kind="multi").replace("Time (s)", "Time (ms)")

    z = tmp_path / "ms.zip"
    with zipfile.ZipFile(z, "w") as zf:
        zf.writestr("Accelerometer.csv", in_ms(w.time_s, w.total_mps2))
        zf.writestr("Gravity.csv", in_ms(w.time_s[::2], w.gravity_mps2[::2]))
        zf.writestr("meta/device.csv", '"property","value"\n"deviceModel","SM-G991B"\n')
    rec = read_recording(z)
    assert rec.metadata["vertical_method"] == METHOD_GRAVITY
    assert _notes(rec) == []
    truth = np.interp(rec.time_s, w.time_s, w.vertical_mps2)
    err = np.sqrt(np.mean((rec.acceleration_mps2 - truth) ** 2) / np.mean(truth**2))
    assert err < 0.02, f"vertical off by {err:.1%}"


def test_coverage_rule_tolerates_a_second_at_each_end():
    from pedsense.recordings.assemble import AUX_MAX_DISTANCE_S, stream_coverage_problem

    acc = np.arange(2000) / 100.0  # 0 to 19.99 s
    g = np.ones((1, 3))
    inside = np.arange(0.5, 19.5, 0.02)
    assert stream_coverage_problem(acc, inside, np.repeat(g, inside.size, 0)) is None
    short = np.arange(0.0, 19.99 - AUX_MAX_DISTANCE_S - 0.2, 0.02)
    assert "does not cover" in stream_coverage_problem(acc, short, np.repeat(g, short.size, 0))
    nan = np.full((inside.size, 3), np.nan)
    assert "0 usable sample" in stream_coverage_problem(acc, inside, nan)


# ---------------------------------------------------------------- L2: pedsense CSV sample rate


def _pedsense_csv(path, time_s, sidecar=None):
    a = 0.5 * np.sin(2 * np.pi * 2.0 * np.arange(time_s.size) / 100.0)
    write_pedsense_csv(path, time_s, [a], sidecar)
    return path


@pytest.mark.parametrize("scale, rate", [(1e9, "1e-07 Hz"), (1000.0, "0.1 Hz")])
def test_pedsense_csv_with_an_impossible_rate_is_refused(tmp_path, run_cli, scale, rate):
    """time_s in ns (or 0.1 Hz): refused naming the file, not later as a band with no file."""
    p = _pedsense_csv(tmp_path / "slow.csv", np.arange(2000) / 100.0 * scale)
    one_error_line(run_cli("inspect", p), str(p), rate, "5 Hz to 5 kHz")
    with pytest.raises(RecordingError, match="sample rate"):
        read_recordings(p)


def test_too_slow_pedsense_baseline_is_named(tmp_path, run_cli):
    good = _pedsense_csv(tmp_path / "good.csv", np.arange(2000) / 100.0)
    bad = _pedsense_csv(tmp_path / "ns.csv", np.arange(2000) / 100.0 * 1e9)
    one_error_line(run_cli("identify", good, "--baseline", bad), str(bad), "1e-07 Hz")


def test_too_fast_pedsense_csv_is_refused(tmp_path, run_cli):
    p = _pedsense_csv(tmp_path / "fast.csv", np.arange(50_000) / 10_000.0)
    one_error_line(run_cli("inspect", p), str(p), "1e+04 Hz", "5 Hz to 5 kHz")


@pytest.mark.parametrize("rate, n", [(5.0, 100), (5000.0, 25_000)])
def test_pedsense_csv_at_the_rate_limits_is_read(tmp_path, rate, n):
    p = _pedsense_csv(tmp_path / "edge.csv", np.arange(n) / rate)
    (rec,) = read_recordings(p)
    assert rec.sample_rate_hz == pytest.approx(rate)


# ---------------------------------------------------------------- L3: broken phyphox clock


def _with_time_csv(path, rows: list[str]):
    """A phyphox zip export whose meta/time.csv has the given data rows."""
    src = phyphox_zip(path.with_name("src_" + path.name), walk(duration_s=20))
    head = '"event","experiment time","system time","system time text"'
    with zipfile.ZipFile(src) as zin, zipfile.ZipFile(path, "w") as zout:
        for info in zin.infolist():
            data = zin.read(info)
            if info.filename == "meta/time.csv":
                data = ("\n".join([head, *rows]) + "\n").encode()
            zout.writestr(info.filename, data)
    return path


_TEXT = '"2023-11-14 22:13:20.000 UTC+00:00"'
_PAUSE = f'"PAUSE",2.0E+01,1.700000020E+09,{_TEXT}'


@pytest.mark.parametrize("system, shown", [("nan", "nan"), ("1.0E+300", "1e+300"),
                                           ("-1.7E+09", "-1.7e+09")])
def test_broken_phyphox_system_time_gives_a_note(tmp_path, system, shown):
    z = _with_time_csv(tmp_path / "t.zip", [f'"START",0.0E+00,{system},{_TEXT}', _PAUSE])
    rec = read_recording(z)
    assert "start_time_utc" not in rec.metadata
    (note,) = _notes(rec)
    assert "t.zip:meta/time.csv" in note and f"system time {shown}" in note
    assert "not a date" in note and "no start time" in note
    assert rec.duration_s == pytest.approx(20.0)  # the acceleration is still read


def test_broken_phyphox_experiment_time_gives_a_note(tmp_path):
    z = _with_time_csv(tmp_path / "e.zip", [f'"START",nan,1.7E+09,{_TEXT}', _PAUSE])
    (note,) = _notes(read_recording(z))
    assert "experiment time nan" in note


def test_unknown_phyphox_event_gives_a_note(tmp_path, run_cli):
    z = _with_time_csv(tmp_path / "j.zip", [f'"JUMP",0.0E+00,1.7E+09,{_TEXT}', _PAUSE])
    rec = read_recording(z)
    assert "start_time_utc" not in rec.metadata
    notes = _notes(rec)
    assert any("'JUMP'" in n and "not START or PAUSE" in n for n in notes), notes
    assert any("no START row" in n for n in notes), notes
    res = run_cli("inspect", z)
    assert res.code == 0 and "note:      " in res.out and "JUMP" in res.out


def test_unknown_event_beside_a_good_clock_keeps_the_clock(tmp_path):
    z = _with_time_csv(tmp_path / "k.zip", [f'"START",0.0E+00,1.7E+09,{_TEXT}',
                                            f'"LAP",5.0E+00,1.700000005E+09,{_TEXT}', _PAUSE])
    rec = read_recording(z)
    assert rec.metadata["start_time_utc"].startswith("2023-11-14T22:13:20")
    (note,) = _notes(rec)
    assert "'LAP'" in note


def _with_time_bytes(path, data: bytes):
    src = phyphox_zip(path.with_name("src_" + path.name), walk(duration_s=20))
    with zipfile.ZipFile(src) as zin, zipfile.ZipFile(path, "w") as zout:
        for info in zin.infolist():
            zout.writestr(info.filename, data if info.filename == "meta/time.csv"
                          else zin.read(info))
    return path


@pytest.mark.parametrize("data", [b"", b"\x00\x01\x02\xff" * 50,
                                  b'"event","experiment time"\n"START",0\n',
                                  b'"event","experiment time","system time"\n"START",x,y\n'])
def test_an_unreadable_phyphox_clock_table_costs_the_clock_only(tmp_path, data):
    """An empty, binary, two-column or non-numeric meta/time.csv used to refuse the whole
    recording; like a clock with a bad value, it is now ignored with a note."""
    z = _with_time_bytes(tmp_path / "u.zip", data)
    rec = read_recording(z)
    assert "start_time_utc" not in rec.metadata
    notes = _notes(rec)
    assert any("u.zip:meta/time.csv" in n and "its clock is ignored" in n for n in notes), notes
    assert rec.duration_s == pytest.approx(20.0)


def test_good_phyphox_clock_gives_no_note(tmp_path):
    rec = read_recording(phyphox_zip(tmp_path / "ok.zip", walk(duration_s=20)))
    assert rec.metadata["start_time_utc"].startswith("2023-11-14T22:13:20")
    assert _notes(rec) == []


def test_broken_clock_sheet_in_a_phyphox_xlsx_gives_a_note(tmp_path):
    p = phyphox_workbook(tmp_path / "walk.xlsx", walk(duration_s=20),
                         [["START", 0.0, "yesterday", ""]])
    rec = read_recording(p)
    assert "start_time_utc" not in rec.metadata
    (note,) = _notes(rec)
    assert "Metadata Time" in note and "system time nan" in note


# ---------------------------------------------------------------- L4: UTF-8 byte-order mark


def test_pedsense_csv_with_a_bom_is_read(tmp_path, run_cli):
    plain = _pedsense_csv(tmp_path / "plain.csv", np.arange(2000) / 100.0)
    bom = tmp_path / "bom.csv"
    bom.write_bytes(b"\xef\xbb\xbf" + plain.read_bytes())
    assert looks_like_pedsense_csv("\ufefftime_s,pedestrian_1_acceleration_mps2")
    assert detect_format(bom) == "pedsense-csv"
    (a,), (b,) = read_recordings(plain), read_recordings(bom)
    np.testing.assert_array_equal(a.acceleration_mps2, b.acceleration_mps2)
    res = run_cli("inspect", bom)
    assert res.code == 0, res.err
    assert "pedsense-csv" in res.out


def test_pedsense_csv_with_a_bom_and_a_cut_last_line(tmp_path):
    p = _pedsense_csv(tmp_path / "cut.csv", np.arange(2000) / 100.0)
    p.write_bytes(b"\xef\xbb\xbf" + p.read_bytes()[:-5])
    (rec,) = read_recordings(p)
    assert rec.n_samples == 1999
    assert "no line ending" in _notes(rec)[0]


def test_pedsense_sidecar_with_a_bom_is_read(tmp_path):
    p = _pedsense_csv(tmp_path / "s.csv", np.arange(2000) / 100.0,
                      {"pedestrians": [{"activity": "walking", "mass_kg": 70.0}]})
    side = p.with_suffix(".json")
    side.write_bytes(b"\xef\xbb\xbf" + side.read_bytes())
    (rec,) = read_recordings(p)
    assert rec.metadata["activity"] == "walking" and rec.metadata["mass_kg"] == 70.0


# ---------------------------------------------------------------- L7: too many columns


def test_table_too_wide_to_sniff_says_too_many_columns(tmp_path, run_cli):
    """100 001 columns in the header and in every row: not 'more fields than the header'."""
    n = 100_001
    header = ",".join(["time"] + [f"c{i}" for i in range(n - 1)])
    rows = [",".join([f"{k / 100:.2f}"] + ["0.1"] * (n - 1)) for k in range(5)]
    p = tmp_path / "wide.csv"
    p.write_text("\n".join([header, *rows]) + "\n")
    line = one_error_line(run_cli("inspect", p), str(p), "too many columns", "100001")
    assert "more fields than the header" not in line


def test_rows_longer_than_the_header_keep_their_message(tmp_path, run_cli):
    rows = [f"{k / 100:.2f},0.1,0.2,9.8,7" for k in range(2000)]
    p = tmp_path / "long_rows.csv"
    p.write_text("\n".join(["time (s),ax,ay,az", *rows]) + "\n")
    one_error_line(run_cli("inspect", p), str(p), "rows have more fields than the header")


# ---------------------------------------------------------------- L12: FIFOs, devices, sockets


def _release(fifo) -> None:
    """Let a reader blocked opening ``fifo`` go on (it then reads an empty file)."""
    try:
        os.close(os.open(fifo, os.O_WRONLY | os.O_NONBLOCK))
    except OSError:
        pass


@pytest.mark.timeout(30)
@pytest.mark.parametrize("reader", [read_recording, read_recordings])
def test_fifo_is_refused_without_being_opened(tmp_path, reader):
    fifo = tmp_path / "f.csv"
    os.mkfifo(fifo)
    try:
        with pytest.raises(RecordingError, match=r"f\.csv: is a named pipe \(FIFO\)"):
            reader(fifo)
    finally:
        _release(fifo)


@pytest.mark.timeout(60)
def test_fifo_as_file_or_baseline_gives_one_line_in_the_cli(tmp_path):
    fifo = tmp_path / "f.csv"
    os.mkfifo(fifo)
    good = _pedsense_csv(tmp_path / "good.csv", np.arange(2000) / 100.0)
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path / "numba"),
               MPLCONFIGDIR=str(tmp_path / "mpl"))
    for args in (["inspect", str(fifo)], ["identify", str(good), "--baseline", str(fifo)]):
        try:
            res = subprocess.run([sys.executable, "-m", "pedsense", *args], capture_output=True,
                                 text=True, timeout=40, env=env)
        finally:
            _release(fifo)
        assert res.returncode == 2, res.stderr
        lines = res.stderr.strip().splitlines()
        assert len(lines) == 1 and str(fifo) in lines[0] and "FIFO" in lines[0], res.stderr


def test_character_device_is_refused(run_cli):
    one_error_line(run_cli("inspect", os.devnull), os.devnull, "character device")


def test_socket_is_refused(tmp_path, run_cli):
    path = tmp_path / "s.csv"
    with socket.socket(socket.AF_UNIX, socket.SOCK_STREAM) as s:
        s.bind(str(path))
        one_error_line(run_cli("inspect", path), str(path), "is a socket")


@pytest.mark.timeout(30)
def test_fifo_sidecar_is_refused(tmp_path, run_cli):
    p = _pedsense_csv(tmp_path / "r.csv", np.arange(2000) / 100.0)
    os.mkfifo(p.with_suffix(".json"))
    try:
        one_error_line(run_cli("inspect", p), "r.json", "sidecar", "FIFO")
    finally:
        _release(p.with_suffix(".json"))


def test_folder_sidecar_is_refused(tmp_path, run_cli):
    p = _pedsense_csv(tmp_path / "d.csv", np.arange(2000) / 100.0)
    p.with_suffix(".json").mkdir()
    one_error_line(run_cli("inspect", p), "d.json", "sidecar is a folder")


@pytest.mark.timeout(30)
def test_fifo_inside_an_export_folder_is_skipped(tmp_path):
    folder = tmp_path / "exp"
    folder.mkdir()
    with zipfile.ZipFile(phyphox_zip(tmp_path / "e.zip", walk(duration_s=20))) as zf:
        zf.extractall(folder)
    os.mkfifo(folder / "Extra.csv")
    try:
        assert "Extra.csv" not in Bundle(folder).names
        rec = read_recording(folder)
        assert rec.metadata["format"] == "phyphox"
    finally:
        _release(folder / "Extra.csv")


@pytest.mark.parametrize("back_s, kept", [(5.0, False), (0.0005, True)])
def test_a_phyphox_clock_set_back_in_a_pause_costs_the_clock_only(tmp_path, back_s, kept):
    """A START whose system time lies before the previous START's plus the experiment time
    since (the phone's clock set back during a pause) ran the mapped samples backwards and
    refused the whole recording ('clock is not monotonic'); now the clock is ignored with a
    note. phyphox's millisecond rounding is within the tolerance."""
    s0 = 1.7e9
    z = _with_time_csv(tmp_path / "b.zip", [
        f'"START",0.0E+00,{s0!r},{_TEXT}', f'"PAUSE",1.0E+01,{s0 + 10.0!r},{_TEXT}',
        f'"START",1.0E+01,{s0 + 10.0 - back_s!r},{_TEXT}', _PAUSE])
    rec = read_recording(z)
    assert rec.duration_s == pytest.approx(20.0, abs=0.02)
    assert ("start_time_utc" in rec.metadata) is kept
    notes = _notes(rec)
    if kept:
        assert notes == []
    else:
        (note,) = notes
        assert "b.zip:meta/time.csv" in note and "(START)" in note and "set back" in note
        assert "5 s earlier" in note and "its clock is ignored" in note
