"""Readers for each phone format, on files generated here that mirror what the apps write."""

from __future__ import annotations

import zipfile

import numpy as np
import pytest
from recfixtures import (
    G,
    generic_csv,
    phyphox_table,
    phyphox_workbook,
    phyphox_zip,
    sensor_logger_files,
    sensor_logger_json,
    walk,
    write_folder,
    write_zip,
)

from pedsense.errors import RecordingError
from pedsense.recordings import FORMATS, Recording, detect_format, read_recording, read_recordings
from pedsense.recordings.pedsense_csv import write_pedsense_csv
from pedsense.recordings.vertical import METHOD_GRAVITY, METHOD_LOWPASS, METHOD_QUATERNION


def _match(rec: Recording, w, tol: float = 0.02, t0: float | None = None) -> float:
    """Relative RMS error of the recovered vertical against the truth.

    ``t0``: the truth's time that the recording calls 0 (default: the recording
    starts with the truth's first sample).
    """
    t_truth = w.time_s - t0 if t0 is not None else w.time_s - w.time_s[0] + rec.time_s[0]
    truth = np.interp(rec.time_s, t_truth, w.vertical_mps2)
    err = np.sqrt(np.mean((rec.acceleration_mps2 - truth) ** 2)) / np.sqrt(np.mean(truth**2))
    assert err < tol, f"vertical off by {err:.3%}"
    return err


# ---------------------------------------------------------------- phyphox


@pytest.mark.parametrize(
    "sep,decimal",
    [(",", "."), ("\t", "."), (";", "."), ("\t", ","), (";", ",")],
    ids=["comma", "tab", "semicolon", "tab-decimal-comma", "semicolon-decimal-comma"],
)
def test_phyphox_csv_separators_and_decimal_comma(tmp_path, sep, decimal):
    w = walk(duration_s=12, roll_rad=0.0, pitch_rad=0.0)
    p = tmp_path / "Raw Data.csv"
    p.write_text(phyphox_table(w.time_s, w.total_mps2, sep, decimal, "with g"))
    assert detect_format(p) == "phyphox"
    rec = read_recording(p)
    assert rec.metadata["format"] == "phyphox"
    assert rec.sample_rate_hz == pytest.approx(100.0, rel=1e-6)
    assert rec.metadata["vertical_method"] == METHOD_LOWPASS
    assert rec.metadata["vertical_approximate"] is True
    # Flat phone, constant orientation: the low-pass estimate is essentially exact.
    _match(rec, w, tol=0.03)


@pytest.mark.parametrize("unit", ["m/s^2", "m/s²"])
def test_phyphox_units_written_both_ways(tmp_path, unit):
    w = walk(duration_s=10)
    p = tmp_path / "a.csv"
    p.write_text(phyphox_table(w.time_s, w.total_mps2, unit=unit), encoding="utf-8")
    rec = read_recording(p, format="phyphox")
    _match(rec, w, tol=0.03)


def test_phyphox_multisensor_header(tmp_path):
    w = walk(duration_s=10)
    p = tmp_path / "Accelerometer.csv"
    p.write_text(phyphox_table(w.time_s, w.total_mps2, kind="multi"))
    rec = read_recording(p, format="phyphox")
    assert rec.metadata["columns"]["acceleration"][0] == "X (m/s^2)"
    _match(rec, w, tol=0.03)


def test_phyphox_linear_acceleration_has_no_gravity_reference(tmp_path):
    w = walk(duration_s=10, roll_rad=0.0, pitch_rad=0.0)
    p = tmp_path / "lin.csv"
    p.write_text(phyphox_table(w.time_s, w.linear_mps2, kind="linear"))
    rec = read_recording(p)
    assert "principal axis" in rec.metadata["vertical_method"]
    assert rec.metadata["vertical_approximate"] is True
    # Sign is arbitrary, the waveform is the vertical one (the phone is flat here).
    truth = w.vertical_mps2
    c = np.corrcoef(rec.acceleration_mps2, truth)[0, 1]
    assert abs(c) > 0.97


def test_phyphox_zip_meta_device_and_pause_gaps(tmp_path):
    w = walk(duration_s=30)
    p = phyphox_zip(tmp_path / "walk.zip", w, pauses=[(10.0, 5.0), (20.0, 3.0)])
    assert detect_format(p) == "phyphox"
    rec = read_recording(p)
    assert rec.metadata["device"] == "google Pixel 6"
    assert rec.metadata["start_time_utc"].startswith("2023-11-14T22:13:20")
    assert rec.metadata["pauses"] == 3
    segs = rec.segments()
    assert len(segs) == 3
    gaps = np.diff(rec.time_s)[rec.gap_indices()]
    np.testing.assert_allclose(gaps, [5.0 + 0.01, 3.0 + 0.01], atol=1e-6)
    assert rec.time_s[-1] == pytest.approx(w.time_s[-1] + 8.0, abs=1e-6)
    assert rec.metadata["vertical_method"] == METHOD_LOWPASS


def test_phyphox_zip_decimal_comma_meta(tmp_path):
    w = walk(duration_s=20)
    p = phyphox_zip(tmp_path / "w.zip", w, pauses=[(10.0, 2.0)], sep=";", decimal=",")
    rec = read_recording(p)
    assert len(rec.segments()) == 2


def test_phyphox_export_folder(tmp_path):
    w = walk(duration_s=10)
    z = phyphox_zip(tmp_path / "w.zip", w)
    folder = tmp_path / "export"
    with zipfile.ZipFile(z) as zf:
        zf.extractall(folder)
    assert detect_format(folder) == "phyphox"
    rec = read_recording(folder)
    assert rec.metadata["device"] == "google Pixel 6"


def test_phyphox_xlsx(tmp_path):
    w = walk(duration_s=20)
    p = phyphox_workbook(tmp_path / "walk.xlsx", w, [
        ["START", 0.0, 1_700_000_000.0, ""], ["PAUSE", 10.0, 1_700_000_010.0, ""],
        ["START", 10.0, 1_700_000_016.0, ""]],
        absolute=True, device=[["deviceModel", "iPhone 13"], ["deviceBrand", "Apple"]])
    assert detect_format(p) == "xlsx"
    rec = read_recording(p)
    assert rec.metadata["format"] == "phyphox"
    assert rec.metadata["device"] == "Apple iPhone 13"
    assert len(rec.segments()) == 2
    # the 6 s pause between the two STARTs (10 s -> 16 s system time) is a gap of 6 s
    np.testing.assert_allclose(np.diff(rec.time_s)[rec.gap_indices()], [6.0 + 0.01], atol=1e-6)


# ---------------------------------------------------------------- Sensor Logger


def test_sensor_logger_folder_android_uses_gravity_stream(tmp_path):
    w = walk(duration_s=15, sway_rad=0.3)
    folder = write_folder(tmp_path / "export", sensor_logger_files(w, "android"))
    assert detect_format(folder) == "sensor-logger"
    rec = read_recording(folder)
    assert rec.metadata["vertical_method"] == METHOD_GRAVITY
    assert rec.metadata["vertical_approximate"] is False
    assert rec.metadata["timing"]["dropped_negative_time_rows"] == 3
    assert rec.metadata["start_time_utc"].startswith("2023-10-22")
    assert rec.time_s[0] >= 0
    # Gravity arrives at half the rate and is interpolated; the phone sways at the
    # pacing rate, which a low-pass could not follow, the gravity stream can.
    _match(rec, w, tol=0.02, t0=w.time_s[3])


def test_sensor_logger_zip_and_nested_folder(tmp_path):
    w = walk(duration_s=10)
    z = write_zip(tmp_path / "export.zip", sensor_logger_files(w), prefix="2023-10-22_18-40-00/")
    assert detect_format(z) == "sensor-logger"
    rec = read_recording(z)
    _match(rec, w, t0=w.time_s[3])


def test_sensor_logger_android_accelerometer_has_no_gravity(tmp_path):
    """Android's Accelerometer.csv is linear acceleration: it needs Gravity.csv to be projected."""
    w = walk(duration_s=10, sway_rad=0.2)
    files = sensor_logger_files(w, "android", streams=("Accelerometer", "Gravity"))
    rec = read_recording(write_folder(tmp_path / "e", files))
    assert rec.metadata["vertical_method"] == METHOD_GRAVITY
    _match(rec, w, t0=w.time_s[3])


@pytest.mark.parametrize("standardised", [False, True, None])
def test_sensor_logger_ios_sign(tmp_path, standardised):
    """iOS flips every axis unless standardised; the quaternion check only passes with the right sign."""
    w = walk(duration_s=12, sway_rad=0.2)
    files = sensor_logger_files(
        w, "ios", standardised=standardised, streams=("TotalAcceleration", "Orientation")
    )
    rec = read_recording(write_folder(tmp_path / "ios", files))
    assert rec.metadata["platform"] == "ios"
    assert rec.metadata["ios_sign_flipped"] is (not standardised)
    assert rec.metadata["vertical_method"] == METHOD_QUATERNION
    _match(rec, w, t0=w.time_s[3])


def test_sensor_logger_ios_linear_with_orientation_sign(tmp_path):
    """Gravity-free iOS data projected on the quaternion: a missing flip would invert the signal."""
    w = walk(duration_s=10)
    files = sensor_logger_files(
        w, "ios", standardised=False, streams=("Accelerometer", "Orientation")
    )
    rec = read_recording(write_folder(tmp_path / "ios", files))
    _match(rec, w, t0=w.time_s[3])


def test_sensor_logger_total_only_falls_back_to_lowpass(tmp_path):
    w = walk(duration_s=12)
    files = sensor_logger_files(w, streams=("TotalAcceleration",))
    rec = read_recording(write_folder(tmp_path / "e", files))
    assert rec.metadata["vertical_method"] == METHOD_LOWPASS
    assert rec.metadata["vertical_approximate"] is True
    # no sway: the low-pass estimate still recovers the vertical of a tilted phone
    _match(rec, w, tol=0.03, t0=w.time_s[3])


def test_sensor_logger_single_csv_in_export_uses_siblings(tmp_path):
    w = walk(duration_s=10)
    folder = write_folder(tmp_path / "e", sensor_logger_files(w))
    rec = read_recording(folder / "TotalAcceleration.csv")
    assert rec.metadata["vertical_method"] == METHOD_GRAVITY
    _match(rec, w, t0=w.time_s[3])


def test_sensor_logger_json_export(tmp_path):
    w = walk(duration_s=10)
    p = tmp_path / "export.json"
    p.write_text(sensor_logger_json(w))
    assert detect_format(p) == "sensor-logger"
    rec = read_recording(p)
    assert rec.metadata["device"] == "JSON Phone"
    assert rec.metadata["vertical_method"] == METHOD_GRAVITY
    _match(rec, w)


# ---------------------------------------------------------------- generic CSV


@pytest.mark.parametrize("time_unit", ["s", "ms", "ns", "iso"])
@pytest.mark.parametrize("header", [True, False])
@pytest.mark.parametrize("accel_unit", ["m/s^2", "g"])
def test_generic_csv_time_units_headers_and_g(tmp_path, time_unit, header, accel_unit):
    # (ISO timestamps without a header are recognised by content)
    w = walk(duration_s=10, rate_hz=50.0)
    p = tmp_path / "acc.csv"
    p.write_text(generic_csv(w, time_unit, header, accel_unit))
    assert detect_format(p) == "csv"
    rec = read_recording(p)
    assert rec.metadata["format"] == "csv"
    assert rec.sample_rate_hz == pytest.approx(50.0, rel=1e-5)
    assert rec.duration_s == pytest.approx(10.0, rel=1e-3)
    if time_unit == "ns":
        assert rec.metadata["start_time_utc"].startswith("2020-09-13")
    if time_unit == "iso":
        assert rec.metadata["time_unit"] == "ISO 8601"
    expected_units = "g" if accel_unit == "g" else "m/s^2"
    assert rec.metadata.get("units_detected", expected_units) == expected_units
    _match(rec, w, tol=0.03)


def test_generic_csv_vertical_column_with_gravity(tmp_path):
    w = walk(duration_s=10)
    p = tmp_path / "v.csv"
    p.write_text(generic_csv(w, "s", True, vertical_only=True))
    rec = read_recording(p)
    assert rec.metadata["columns"]["acceleration"] == ["acc_vertical (m/s^2)"]
    assert "given vertical column" in rec.metadata["vertical_method"]
    _match(rec, w, tol=0.03)


def test_generic_csv_column_option(tmp_path):
    w = walk(duration_s=10, roll_rad=0, pitch_rad=0)
    p = tmp_path / "v.csv"
    p.write_text(generic_csv(w, "s", False))
    rec = read_recording(p, column="4")  # z axis of a flat phone: the vertical
    assert rec.metadata["columns"]["acceleration"] == [4]
    _match(rec, w, tol=0.03)
    rec3 = read_recording(p, column="2,3,4")
    _match(rec3, w, tol=0.03)
    with pytest.raises(RecordingError, match="no column"):
        read_recording(p, column="9")


def test_generic_csv_integer_columns_are_skipped(tmp_path):
    """Like the Oxford optimisation files: time, accuracy flag, ax, ay, az."""
    w = walk(duration_s=10)
    ns = 583718602288785 + np.round(w.time_s * 1e9).astype(np.int64)
    lines = [
        f"{n},3,{x:.7g},{y:.7g},{z:.7g}" for n, (x, y, z) in zip(ns, w.total_mps2, strict=True)
    ]
    p = tmp_path / "accelerometer.csv"
    p.write_text("\n".join(lines) + "\n")
    rec = read_recording(p)
    assert rec.metadata["columns"]["acceleration"] == [3, 4, 5]
    assert "start_time_utc" not in rec.metadata  # ns since boot, not an epoch
    _match(rec, w, tol=0.03)


def test_generic_csv_in_zip(tmp_path):
    w = walk(duration_s=10)
    z = tmp_path / "one.zip"
    with zipfile.ZipFile(z, "w") as zf:
        zf.writestr("data.csv", generic_csv(w))
    assert detect_format(z) == "csv"
    _match(read_recording(z), w, tol=0.03)


def test_a_zipped_pedsense_csv_is_read_as_one_with_its_sidecar(tmp_path):
    """A pedsense CSV zipped (with its JSON sidecar, or alone) is read as a pedsense CSV: the
    sidecar's activity, mass and start time are kept. It used to be read as a generic CSV
    that ignored the sidecar (activity and mass unknown, the start time lost)."""
    t = np.arange(1000) / 100.0
    a1, a2 = np.sin(2 * np.pi * 3.5 * t), np.cos(2 * np.pi * 3.5 * t)
    peds = [{"activity": "standing", "pedestrian_mass_kg": 71.0,
             "start_time_utc": "2026-03-02T07:00:00+00:00"}, {"activity": "jumping"}]
    csv = tmp_path / "sim.csv"
    write_pedsense_csv(csv, t, [a1, a2], sidecar={"pedestrians": peds})
    z = tmp_path / "sim.zip"
    with zipfile.ZipFile(z, "w") as zf:
        zf.write(csv, "sim.csv")
        zf.write(csv.with_suffix(".json"), "sim.json")
    assert detect_format(z) == "pedsense-csv"
    recs = read_recordings(z)
    assert [r.metadata["activity"] for r in recs] == ["standing", "jumping"]
    assert recs[0].metadata["pedestrian_mass_kg"] == 71.0
    assert recs[0].metadata["start_time_utc"] == "2026-03-02T07:00:00+00:00"
    assert recs[0].provenance["source"] == f"{z}:sim.csv"
    np.testing.assert_array_equal(recs[1].acceleration_mps2, read_recordings(csv)[1].acceleration_mps2)
    assert read_recording(z, column="2").metadata["activity"] == "jumping"
    alone = tmp_path / "alone.zip"
    with zipfile.ZipFile(alone, "w") as zf:
        zf.write(csv, "folder/sim.csv")
    assert [r.metadata.get("activity") for r in read_recordings(alone)] == [None, None]
    assert read_recordings(alone)[0].metadata["format"] == "pedsense-csv"
    bad = tmp_path / "bad.zip"
    with zipfile.ZipFile(bad, "w") as zf:
        zf.write(csv, "sim.csv")
        zf.writestr("sim.json", "{not json")
    with pytest.raises(RecordingError, match=r"bad\.zip:sim\.json: sidecar is not valid JSON") as e:
        read_recordings(bad)
    assert "pedsense-" not in str(e.value)  # the temporary copy is not named


# ---------------------------------------------------------------- pedsense CSV and dispatch


def test_pedsense_csv_dispatch_and_columns(tmp_path):
    t = np.arange(1000) / 100.0
    a1, a2 = np.sin(2 * np.pi * 3.5 * t), np.cos(2 * np.pi * 3.5 * t)
    p = tmp_path / "sim.csv"
    write_pedsense_csv(p, t, [a1, a2])
    assert detect_format(p) == "pedsense-csv"
    recs = read_recordings(p)
    assert len(recs) == 2
    with pytest.raises(RecordingError, match="several pedestrian columns"):
        read_recording(p)
    r2 = read_recording(p, column="pedestrian_2_acceleration_mps2")
    np.testing.assert_allclose(r2.acceleration_mps2, a2, atol=1e-8)
    assert read_recording(p, column="1").metadata["column"] == "pedestrian_1_acceleration_mps2"


def test_format_forcing(tmp_path):
    w = walk(duration_s=10)
    p = tmp_path / "Raw Data.csv"
    p.write_text(phyphox_table(w.time_s, w.total_mps2))
    # The generic reader can read a phyphox CSV too (header names match its patterns).
    assert read_recording(p, format="csv").metadata["format"] == "csv"
    with pytest.raises(RecordingError, match="unknown format"):
        read_recording(p, format="nope")
    with pytest.raises(RecordingError, match="not a pedsense simulation CSV"):
        read_recording(p, format="pedsense-csv")
    assert set(FORMATS) >= {"auto", "pedsense-csv", "phyphox", "sensor-logger", "csv", "xlsx"}


def test_provenance_records_hash_and_steps(tmp_path):
    w = walk(duration_s=10)
    p = tmp_path / "a.csv"
    p.write_text(generic_csv(w))
    rec = read_recording(p)
    assert len(rec.provenance["sha256"]) == 64
    assert rec.provenance["source"] == str(p)
    assert any("vertical" in s for s in rec.provenance["steps"])


def test_g_units_value_check(tmp_path):
    """A g-unit file's gravity is converted to 9.81 m/s^2 before removal."""
    w = walk(duration_s=10, roll_rad=0, pitch_rad=0)
    p = tmp_path / "g.csv"
    p.write_text(generic_csv(w, accel_unit="g", header=False))
    rec = read_recording(p)
    assert rec.metadata["units_detected"] == "g"
    assert np.std(rec.acceleration_mps2) == pytest.approx(np.std(w.vertical_mps2), rel=0.03)
    assert abs(np.mean(rec.acceleration_mps2)) < 0.05 * G


def test_phyphox_multisensor_zip_with_gravity_stream(tmp_path):
    """A multi-sensor export: Accelerometer.csv (X/Y/Z) plus a Gravity.csv at its own rate."""
    w = walk(duration_s=12, sway_rad=0.3)
    z = tmp_path / "multi.zip"
    with zipfile.ZipFile(z, "w") as zf:
        zf.writestr("Accelerometer.csv", phyphox_table(w.time_s, w.total_mps2, kind="multi"))
        zf.writestr("Gravity.csv", phyphox_table(w.time_s[::2], w.gravity_mps2[::2], kind="multi"))
        zf.writestr("meta/device.csv", '"property","value"\n"deviceModel","SM-G991B"\n')
    rec = read_recording(z)
    assert rec.metadata["format"] == "phyphox"
    assert rec.metadata["device"] == "SM-G991B"
    assert rec.metadata["vertical_method"] == METHOD_GRAVITY
    _match(rec, w, tol=0.02)


def test_round_trip_with_the_phyphox_writer(tmp_path):
    """pedsense's own phyphox export (simulate --format phyphox) reads back to the same vertical."""
    from pedsense.recordings.writers import write_phyphox_csv

    t = np.arange(3000) / 100.0
    a = 0.05 * np.sin(2 * np.pi * 3.59 * t) + 0.02 * np.sin(2 * np.pi * 14.37 * t)
    src = Recording(
        time_s=t, acceleration_mps2=a, sample_rate_hz=100.0, provenance={"source": "simulation"}
    )
    p = tmp_path / "sim_phyphox.csv"
    write_phyphox_csv(p, src, tilt_deg=30.0)
    rec = read_recording(p)
    assert rec.metadata["format"] == "phyphox"
    np.testing.assert_allclose(rec.acceleration_mps2, a - a.mean(), atol=1e-6)


def test_column_is_refused_for_app_exports(tmp_path):
    w = walk(duration_s=10)
    d = write_folder(tmp_path / "e", sensor_logger_files(w))
    with pytest.raises(RecordingError, match="column= applies .* force format='csv' to pick"):
        read_recording(d, column="x")


def test_written_files_follow_the_umask_and_leave_no_temporary_behind(tmp_path):
    import os
    import stat

    old = os.umask(0o022)
    try:
        t = np.arange(0, 5, 0.01)
        p = tmp_path / "sim.csv"
        write_pedsense_csv(p, t, [np.sin(t)], {"format": "pedsense-csv"})
        write_pedsense_csv(p, t, [np.cos(t)], {"format": "pedsense-csv"})  # overwrite in place
    finally:
        os.umask(old)
    for f in (p, p.with_suffix(".json")):
        assert stat.S_IMODE(f.stat().st_mode) == 0o644, (f, oct(f.stat().st_mode))
    assert sorted(x.name for x in tmp_path.iterdir()) == ["sim.csv", "sim.json"]
