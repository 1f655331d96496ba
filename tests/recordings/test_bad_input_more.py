"""More bad input: sidecars of the wrong shape, guessed units, implausible values, short records.

Each case must give one line on stderr naming the file (or its sidecar) and the
problem, exit code 2, and no traceback or warning.

Some tests read the Oxford step-counter recordings in ../shared/recordings
(Oxford-step-counter/DataSet on GitHub), CC BY 4.0,
https://creativecommons.org/licenses/by/4.0/; files used unchanged.
"""

from __future__ import annotations

import json
import warnings
import zipfile

import numpy as np
import pytest
from recfixtures import G, phyphox_table, sensor_logger_files, walk, write_zip

from clihelpers import one_error_line
from pedsense.errors import RecordingError
from pedsense.recordings import read_recording
from pedsense.recordings.pedsense_csv import write_pedsense_csv

USER1 = "oxford-step-counter/validation/user1_hand_1506421989895.csv"


def _pedsense_csv(path, duration_s=20.0, rate=100.0, sidecar=None):
    t = np.arange(int(duration_s * rate)) / rate
    a = 0.5 * np.sin(2 * np.pi * 2.0 * t) + 0.01 * np.sin(2 * np.pi * 3.6 * t)
    write_pedsense_csv(path, t, [a], sidecar)
    return path


def _table(path, header, t, cols):
    lines = [header] + [",".join([f"{ti:.6g}"] + [f"{c[i]:.6g}" for c in cols])
                        for i, ti in enumerate(t)]
    path.write_text("\n".join(lines) + "\n")
    return path


def _axes(n, seed=0):
    rng = np.random.default_rng(seed)
    return [0.3 * rng.standard_normal(n), 0.3 * rng.standard_normal(n), G + rng.standard_normal(n)]


# ---------------------------------------------------------------- pedsense CSV sidecars


@pytest.mark.parametrize(
    "sidecar, needle",
    [
        ([1, 2], "must be a JSON object"),
        ({"bridge": 5}, "'bridge' must be an object"),
        ({"pedestrians": 5}, "'pedestrians' must be a list"),
        ({"pedestrians": None}, "'pedestrians' must be a list"),
        ({"pedestrians": [5]}, "pedestrians[0] must be an object"),
        ({"bridge": {"length_m": -33}}, "bridge.length_m must be a positive number, got -33"),
        ({"bridge": {"length_m": "abc"}}, "bridge.length_m must be a number"),
        ({"pedestrians": [{"mass_kg": -5}]}, "mass_kg must be a positive number"),
        ({"pedestrians": [{"pedestrian_mass_kg": "abc"}]}, "pedestrian_mass_kg must be a number"),
        ({"pedestrians": [{"pedestrian_mass_kg": True}]}, "must be a number"),
        ({"pedestrians": [{"activity": "dancing"}]}, "activity must be one of"),
        ({"pedestrians": [{"start_time_utc": 5}]}, "ISO 8601"),
    ],
)
@pytest.mark.parametrize("command", ["inspect", "identify"])
def test_sidecar_of_the_wrong_shape_or_value_names_the_sidecar(
    tmp_path, run_cli, sidecar, needle, command
):
    p = _pedsense_csv(tmp_path / "walk.csv")
    p.with_suffix(".json").write_text(json.dumps(sidecar))
    res = run_cli(command, p)
    one_error_line(res, str(p.with_suffix(".json")), needle)


def test_sidecar_cannot_overwrite_what_the_reader_knows(tmp_path):
    p = _pedsense_csv(tmp_path / "walk.csv",
                      sidecar={"pedestrians": [{"column": 5, "activity": "walking"}]})
    rec = read_recording(p)
    assert rec.metadata["column"] == "pedestrian_1_acceleration_mps2"
    assert rec.metadata["activity"] == "walking"


def test_simulate_sidecar_is_accepted(tmp_path, run_cli):
    from pathlib import Path

    examples = Path(__file__).resolve().parents[2] / "examples"
    out = tmp_path / "two.csv"
    assert run_cli("simulate", examples / "two-pedestrians.toml", "--out", out).code == 0
    rec = read_recording(out, column="1")
    assert rec.metadata["activity"] == "standing" and rec.metadata["span_m"] == 33.0


def test_header_only_pedsense_csv_gives_no_warning(tmp_path, run_cli):
    p = tmp_path / "empty.csv"
    p.write_text("time_s,pedestrian_1_acceleration_mps2\n")
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # numpy's "input contained no data" would raise here
        with pytest.raises(RecordingError, match="data rows"):
            read_recording(p)
    one_error_line(run_cli("inspect", p), str(p), "data rows")


# ---------------------------------------------------------------- time units


@pytest.mark.parametrize("step, n, rate", [(1, 600, "1000 Hz"), (10, 300, "100 Hz")])
def test_time_unit_guess_that_gives_an_implausible_record_is_refused(tmp_path, run_cli, step, n,
                                                                     rate):
    # 1 s steps: ten minutes at 1 Hz, not 0.6 s at 1000 Hz; 10 s steps: 50 min, not 3 s
    p = _table(tmp_path / "slow.csv", "time,ax,ay,az", np.arange(n) * step, _axes(n))
    line = one_error_line(run_cli("inspect", p), str(p), "time unit not given", rate, "time (s)")
    assert "ms" in line


def test_stated_unit_and_plausible_guesses_still_read(tmp_path):
    n = 1500
    p = _table(tmp_path / "ms.csv", "time,ax,ay,az", np.arange(n) * 10, _axes(n))  # 15 s in ms
    rec = read_recording(p)
    assert rec.sample_rate_hz == pytest.approx(100.0)
    assert rec.metadata["time_unit"] == "ms" and rec.metadata["time_unit_from"] == "median step"
    p = _table(tmp_path / "s.csv", "time (s),ax,ay,az", np.arange(n) * 0.01, _axes(n))
    assert read_recording(p).metadata["time_unit_from"] == "column name"


def test_oxford_nanosecond_clock_is_still_guessed(recordings_dir):
    rec = read_recording(recordings_dir / USER1)
    assert rec.metadata["time_unit"] == "ns"
    assert rec.metadata["raw_sample_rate_hz"] == pytest.approx(100.0, rel=1e-3)
    assert rec.duration_s > 100


# ---------------------------------------------------------------- magnitudes


def test_three_axes_in_mm_per_s2_are_named(tmp_path, run_cli):
    n = 2000
    ax, ay, az = _axes(n)
    p = _table(tmp_path / "mm.csv", "time (s),ax,ay,az", np.arange(n) / 100,
               [ax * 1000 + 10, ay * 1000 + 20, az * 1000])
    one_error_line(run_cli("inspect", p), str(p), "mm/s^2", "1000 x g")


def test_three_axes_in_milli_g_are_named(tmp_path, run_cli):
    n = 2000
    ax, ay, az = _axes(n)
    p = _table(tmp_path / "mg.csv", "time (s),ax,ay,az", np.arange(n) / 100,
               [ax / G * 1000, ay / G * 1000, az / G * 1000])
    one_error_line(run_cli("inspect", p), str(p), "milli-g")


@pytest.mark.parametrize(
    "header, scale",
    [("time (s),ax,ay,az", 1e300), ("time (s),vertical", 1e200), ("time (s),ax,ay,az", 1e4)],
)
def test_values_no_phone_can_measure_are_refused(tmp_path, run_cli, header, scale):
    n = 2000
    cols = _axes(n)[: 3 if "ax" in header else 1]
    cols = [c * scale for c in cols] if "ax" in header else [cols[0] * scale + scale]
    p = _table(tmp_path / "huge.csv", header, np.arange(n) / 100, cols)
    for args in ((), ("--json",)):
        one_error_line(run_cli("inspect", p, *args), str(p), "16 g")


def test_huge_values_in_a_pedsense_csv_are_refused(tmp_path, run_cli):
    t = np.arange(2000) / 100
    p = tmp_path / "sim.csv"
    write_pedsense_csv(p, t, [1e300 * np.sin(t)])
    one_error_line(run_cli("inspect", p, "--json"), str(p), "16 g")


def test_inspect_json_is_strict_json(tmp_path, run_cli):
    p = _pedsense_csv(tmp_path / "walk.csv")
    res = run_cli("inspect", p, "--json")
    assert res.code == 0, res.err

    def no_constants(name):
        raise AssertionError(f"{name} in the JSON report")

    json.loads(res.out, parse_constant=no_constants)


def test_inspect_report_maps_non_finite_numbers_to_none():
    from pedsense.recordings import Recording, inspect_recording
    from pedsense.recordings.inspect import format_report

    t = np.arange(200) / 10
    rec = Recording(t, 1e200 * np.sin(t), 10.0)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        report = inspect_recording(rec)
    json.dumps(report, allow_nan=False)
    assert report["rms_acceleration_mps2"] is None
    assert "not finite" in format_report(report)


# ---------------------------------------------------------------- gravity, quaternions, length


def _sensor_logger_zip(path, streams, blank):
    """A Sensor Logger zip whose ``blank`` stream has every value (after the clock) set to 0."""
    files = sensor_logger_files(walk(duration_s=12), streams=streams)
    lines = files[blank].splitlines()
    files[blank] = "\n".join(
        [lines[0]] + [",".join(ln.split(",")[:2] + ["0"] * (ln.count(",") - 1)) for ln in lines[1:]]
    ) + "\n"
    return write_zip(path, files)


def test_zero_gravity_stream_is_refused(tmp_path, run_cli):
    z = _sensor_logger_zip(tmp_path / "zg.zip", ("TotalAcceleration", "Gravity"), "Gravity.csv")
    one_error_line(run_cli("inspect", z), str(z), "gravity stream", "9.81")


def test_zero_orientation_quaternion_is_refused(tmp_path, run_cli):
    z = _sensor_logger_zip(tmp_path / "zq.zip", ("TotalAcceleration", "Orientation"),
                           "Orientation.csv")
    one_error_line(run_cli("inspect", z), str(z), "quaternion")


def test_constant_record_is_refused(tmp_path, run_cli):
    n = 2000
    p = _table(tmp_path / "const.csv", "time (s),ax,ay,az", np.arange(n) / 100,
               [np.full(n, 0.1), np.full(n, 0.2), np.full(n, 9.8)])
    one_error_line(run_cli("inspect", p), str(p), "constant")


def test_short_records_are_refused(tmp_path, run_cli):
    from pedsense.recordings.plausibility import MIN_DURATION_S

    p = _table(tmp_path / "short.csv", "time (s),ax,ay,az", np.arange(20) / 100, _axes(20))
    one_error_line(run_cli("inspect", p), str(p), "too short", "0.2 s", f"{MIN_DURATION_S:g} s")
    p = _pedsense_csv(tmp_path / "sim.csv", duration_s=0.2)
    one_error_line(run_cli("identify", p), str(p), "too short")


def test_a_record_split_by_gaps_needs_one_long_enough_stretch(tmp_path):
    t = np.concatenate([np.arange(300) / 100, 20 + np.arange(300) / 100])  # 2 x 3 s
    p = _table(tmp_path / "gaps.csv", "time (s),ax,ay,az", t, _axes(600))
    with pytest.raises(RecordingError, match="longest continuous stretch"):
        read_recording(p)


# ---------------------------------------------------------------- naming the real problem


def test_text_in_a_numeric_column_is_named_with_its_row(tmp_path, run_cli):
    n = 2000
    p = _table(tmp_path / "abc.csv", "time (s),ax,ay,az", np.arange(n) / 100, _axes(n))
    lines = p.read_text().splitlines()
    parts = lines[101].split(",")
    parts[3] = "abc"
    lines[101] = ",".join(parts)
    p.write_text("\n".join(lines) + "\n")
    one_error_line(run_cli("inspect", p), str(p), "non-numeric value 'abc' at data row 101",
                    "column az")


def test_text_in_phyphox_and_sensor_logger_axes_is_named(tmp_path, run_cli):
    w = walk(duration_s=10)
    lines = phyphox_table(w.time_s, w.total_mps2).splitlines()
    parts = lines[60].split(",")
    parts[2] = "abc"
    lines[60] = ",".join(parts)
    p = tmp_path / "phyphox.csv"
    p.write_text("\n".join(lines) + "\n")
    one_error_line(run_cli("inspect", p), str(p), "'abc' at data row 60",
                    "column Acceleration y")
    files = sensor_logger_files(w)
    lines = files["TotalAcceleration.csv"].splitlines()
    parts = lines[50].split(",")
    parts[2] = "abc"
    lines[50] = ",".join(parts)
    files["TotalAcceleration.csv"] = "\n".join(lines) + "\n"
    z = write_zip(tmp_path / "sl.zip", files)
    one_error_line(run_cli("inspect", z), str(z), "TotalAcceleration.csv",
                    "'abc' at data row 50 of column z")


def test_missing_time_column_is_named(tmp_path, run_cli):
    n = 2000
    ax, ay, az = _axes(n)
    p = tmp_path / "notime.csv"
    p.write_text("ax,ay,az\n" + "\n".join(f"{x:.5f},{y:.5f},{z:.5f}" for x, y, z in
                                         zip(ax, ay, az, strict=True)) + "\n")
    one_error_line(run_cli("inspect", p), str(p), "no time column")


def test_column_option_cannot_choose_the_time_column(tmp_path, run_cli):
    n = 2000
    p = _table(tmp_path / "acc.csv", "time (s),ax,ay,az", np.arange(n) / 100, _axes(n))
    for col in ("1", "time (s)", "1,3,4"):
        one_error_line(run_cli("inspect", p, "--column", col), str(p), "is the time column")
    assert run_cli("inspect", p, "--column", "4").code == 0


def test_column_option_on_oxford_file(run_cli, recordings_dir):
    p = recordings_dir / USER1
    one_error_line(run_cli("inspect", p, "--column", "1"), "column 1", "time column")
    one_error_line(run_cli("inspect", p, "--column", "6"), "column 6", "a count")
    res = run_cli("inspect", p, "--column", "2,3,4", "--json")
    assert res.code == 0, res.err
    assert json.loads(res.out)["rms_acceleration_mps2"] < 10


def test_truncated_zip_is_called_so(tmp_path, run_cli):
    z = write_zip(tmp_path / "full.zip", sensor_logger_files(walk(duration_s=12)))
    cut = tmp_path / "cut.zip"
    cut.write_bytes(z.read_bytes()[:300])
    assert not zipfile.is_zipfile(cut)
    one_error_line(run_cli("inspect", cut), str(cut), "corrupt or truncated zip")


def test_a_sidecar_may_declare_a_deck_sensor(tmp_path):
    """``deck`` (a sensor lying on the bridge) is one of the activities a sidecar may state."""
    p = _pedsense_csv(tmp_path / "deck.csv", sidecar={"pedestrians": [{"activity": " Deck"}]})
    rec = read_recording(p)
    assert rec.metadata["activity"].strip().lower() == "deck"
    from pedsense.signal import identify

    assert any("adds no body mass" in n for n in identify(rec).notes)
