"""Files the way real apps and users make them (other apps' column layouts, wrong file names,
other encodings, a saturated or silent sensor): each is read right or refused in one line.

Truth comes from the synthetic walk (``recfixtures.walk``): the vertical a reader recovers must
match the walk's own vertical acceleration.
"""

from __future__ import annotations

import gzip
import json

import numpy as np
import pytest
from recfixtures import G, phyphox_table, phyphox_workbook, walk

from clihelpers import one_error_line
from pedsense.recordings import read_recording


def _rel_error(rec, w) -> float:
    """Relative RMS difference between a record's vertical and the walk's, on the walk's clock
    (the low-pass vertical of a phone held at a fixed tilt is within 2 %, as in
    test_rec_formats)."""
    truth = np.interp(rec.time_s, w.time_s - w.time_s[0], w.vertical_mps2)
    err = np.sqrt(np.mean((rec.acceleration_mps2 - truth) ** 2))
    return float(err / np.sqrt(np.mean(truth**2)))


def _csv(path, header, cols, sep=",", fmt="%.6f"):
    lines = [sep.join(header)]
    lines += [sep.join(c if isinstance(c, str) else fmt % c for c in row)
              for row in zip(*cols, strict=True)]
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return path


# ---------------------------------------------------------------- other sensors beside the axes


def test_phyphox_multi_sensor_magnetometer_does_not_replace_the_accelerometer(tmp_path):
    """A multi-sensor export names both sensors' axes bare: "X (m/s^2)" then "X (µT)". The
    magnetometer's columns came later and took the accelerometer's place."""
    w = walk(duration_s=12.0, roll_rad=0.4, pitch_rad=-0.2)
    mag = np.column_stack([20 + 0.5 * np.sin(w.time_s), -5 + 0 * w.time_s, 40 + 0 * w.time_s])
    header = ["Time (s)", *(f"{a} (m/s^2)" for a in "XYZ"), *(f"{a} (µT)" for a in "XYZ")]
    p = _csv(tmp_path / "multi.csv", [f'"{h}"' for h in header],
             [w.time_s, *w.total_mps2.T, *mag.T])
    rec = read_recording(p)
    assert rec.metadata["format"] == "phyphox"
    assert rec.metadata["columns"]["acceleration"] == ["X (m/s^2)", "Y (m/s^2)", "Z (m/s^2)"]
    assert _rel_error(rec, w) < 0.02


def test_a_magnetometer_unit_is_no_time_column_and_time_in_ms_is_named_at_the_end(tmp_path):
    """AndroSensor's layout: every sensor's axes first ("MAGNETIC FIELD X (μT)"), the clock last
    ("Time since start in ms", then a date text). The "t" of "(μT)" was taken for a time name,
    so the magnetometer was the clock ("time column does not advance")."""
    w = walk(duration_s=12.0, roll_rad=0.4, pitch_rad=-0.2)
    n = w.time_s.size
    header = [*(f"ACCELEROMETER {a} (m/s²)" for a in "XYZ"),
              *(f"MAGNETIC FIELD {a} (μT)" for a in "XYZ"),
              "Time since start in ms ", "YYYY-MO-DD HH-MI-SS_SSS"]
    ms = [str(int(round(1000 * t))) for t in w.time_s]
    date = [f"2025-12-22 10:40:{int(t):02d}:{int(round(1000 * t)) % 1000:03d}" for t in w.time_s]
    p = _csv(tmp_path / "Sensor_record_20251222_104000_AndroSensor.csv", header,
             [*w.total_mps2.T, *np.full((3, n), 20.0), ms, date], sep=";", fmt="%.4f")
    rec = read_recording(p)
    assert rec.metadata["columns"]["time"] == "Time since start in ms"
    assert rec.metadata["time_unit"] == "ms" and rec.metadata["time_unit_from"] == "column name"
    assert rec.sample_rate_hz == 100.0
    assert _rel_error(rec, w) < 0.02


# ---------------------------------------------------------------- a silent sensor


def test_an_all_zero_accelerometer_is_named_so(tmp_path, run_cli):
    """Leading all-zero rows are a sensor's warm-up and are dropped; when every row is zero the
    refusal said 'only 0 usable data row(s)' of a file with 1200 rows."""
    t = np.arange(1200) / 100.0
    z = np.zeros_like(t)
    p = _csv(tmp_path / "zeros.csv", ['"Time (s)"', *(f'"Acceleration {a} (m/s^2)"' for a in "xyz")],
             [t, z, z, z])
    for cmd in ("inspect", "identify"):
        one_error_line(run_cli(cmd, str(p)), "zeros.csv", "exactly 0 (1200 rows)", "no data")


# ---------------------------------------------------------------- a file under the wrong name


def _phyphox_csv(path, w):
    path.write_text(phyphox_table(w.time_s, w.total_mps2), encoding="utf-8")
    return path


@pytest.mark.parametrize("name", ["walk.json", "walk.xlsx"])
def test_a_table_under_a_json_or_xlsx_name_is_read_as_the_table(tmp_path, name):
    """The name said JSON or xlsx, so the content went to that reader: 'not valid JSON
    (JSONDecodeError)', 'not a readable xlsx workbook (BadZipFile)'."""
    w = walk(duration_s=12.0, roll_rad=0.4, pitch_rad=-0.2)
    rec = read_recording(_phyphox_csv(tmp_path / name, w))
    assert rec.metadata["format"] == "phyphox"
    assert _rel_error(rec, w) < 0.02


def test_a_workbook_named_csv_is_read_as_a_workbook(tmp_path):
    """An xlsx renamed .csv was taken for a zip export: 'not a recognised export (no CSV files
    and 10 other files ...)'."""
    pytest.importorskip("openpyxl")
    w = walk(duration_s=12.0, roll_rad=0.4, pitch_rad=-0.2)
    xlsx = phyphox_workbook(tmp_path / "walk.xlsx", w, [["START", 0.0, 1_700_000_000.0, ""]])
    p = tmp_path / "walk.csv"
    p.write_bytes(xlsx.read_bytes())
    rec = read_recording(p)
    ref = read_recording(xlsx)
    assert rec.metadata["format"] == "phyphox" and rec.metadata["start_time_utc"]
    np.testing.assert_array_equal(rec.acceleration_mps2, ref.acceleration_mps2)
    assert _rel_error(rec, w) < 0.02


def test_a_sensor_logger_json_named_csv_is_read_as_json(tmp_path):
    """The JSON export renamed .csv went to the table parser: 'no data rows'."""
    w = walk(duration_s=12.0, roll_rad=0.4, pitch_rad=-0.2)
    ns = 1_698_000_000_000_000_000 + np.round(w.time_s * 1e9).astype(np.int64)
    recs = [{"sensor": "TotalAcceleration", "time": str(n), "seconds_elapsed": f"{t:.6f}",
             "z": f"{a[2]:.9g}", "y": f"{a[1]:.9g}", "x": f"{a[0]:.9g}"}
            for n, t, a in zip(ns, w.time_s, w.total_mps2, strict=True)]
    p = tmp_path / "export.csv"
    p.write_text(json.dumps(recs), encoding="utf-8")
    rec = read_recording(p)
    assert rec.metadata["format"] == "sensor-logger"
    assert _rel_error(rec, w) < 0.02


# ---------------------------------------------------------------- other encodings


@pytest.mark.parametrize("encode, says", [
    (lambda text: gzip.compress(text.encode()), "gzip-compressed data, not a text table"),
    (lambda text: text.encode("utf-16"), "UTF-16 text"),
    (lambda text: text.encode("utf-16-le"), "UTF-16 text"),
])
def test_compressed_or_utf16_text_is_named(tmp_path, run_cli, encode, says):
    """Both were 'binary data, not a text table', which a text file saved by Excel as
    'Unicode Text' plainly is not."""
    w = walk(duration_s=12.0)
    p = tmp_path / "walk.txt"
    p.write_bytes(encode(phyphox_table(w.time_s, w.total_mps2, sep="\t")))
    for cmd in ("inspect", "identify"):
        one_error_line(run_cli(cmd, str(p)), "walk.txt", says)


# ---------------------------------------------------------------- a saturated sensor


def test_a_saturated_axis_gets_a_note_and_an_unclipped_one_none(tmp_path, run_cli):
    """A phone with a +-2 g range shaken hard (a jump) clips at 19.61 m/s^2: the clipped, flat
    tops add harmonics that no bridge has, and nothing said so."""
    w = walk(duration_s=12.0, roll_rad=0.0, pitch_rad=0.0)
    shaken = w.total_mps2.copy()
    shaken[:, 2] += 15.0 * np.sin(2 * np.pi * 2.0 * w.time_s)  # z is up: peaks at 2.5 g
    limit = 2 * G
    n_over = int(np.sum(shaken[:, 2] >= limit))  # the samples the sensor cannot give
    header = ['"Time (s)"', *(f'"Acceleration {a} (m/s^2)"' for a in "xyz")]
    plain = _csv(tmp_path / "plain.csv", header, [w.time_s, *shaken.T], fmt="%.9g")
    clipped = _csv(tmp_path / "clipped.csv", header,
                   [w.time_s, *np.clip(shaken, -limit, limit).T], fmt="%.9g")
    assert not [n for n in read_recording(plain).metadata.get("notes", []) if "saturat" in n]
    notes = [n for n in read_recording(clipped).metadata["notes"] if "saturat" in n]
    assert len(notes) == 1, notes
    assert f"z stays at {limit:.4g} m/s^2 (2 g" in notes[0] and f"in {n_over} samples" in notes[0]
    res = run_cli("identify", str(clipped))
    assert res.code == 0 and "saturated" in res.out
