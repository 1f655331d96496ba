"""A pedsense sidecar JSON given instead of its CSV is refused in one line pointing to the CSV.

Before, ``pedsense identify walk.json`` read it as a Sensor Logger JSON export and said
``no Accelerometer or TotalAcceleration records``.
"""

from __future__ import annotations

import json

import numpy as np
import pytest
from recfixtures import generic_csv, sensor_logger_json, walk

from pedsense.errors import RecordingError
from pedsense.recordings import read_recording
from pedsense.recordings.pedsense_csv import write_pedsense_csv

SIDECAR = {"scenario": {"simulation": {"duration_s": 10.0}}, "bridge": {"length_m": 33.0},
           "truth": {"bridge_frequencies_hz": [3.59]}, "pedestrians": [{"activity": "walking"}],
           "solver": {}}


def _pedsense(tmp_path, stem="walk"):
    t = np.arange(1000) / 100.0
    a = 0.05 * np.sin(2 * np.pi * 3.6 * t)
    out = tmp_path / f"{stem}.csv"
    write_pedsense_csv(out, t, [a], SIDECAR)
    return out


@pytest.mark.parametrize("command", ["identify", "inspect"])
def test_the_sidecar_of_a_pedsense_csv_points_to_the_csv(tmp_path, run_cli, command):
    csv = _pedsense(tmp_path)
    res = run_cli(command, csv.with_suffix(".json"))
    assert res.code == 2
    line = res.err.strip()
    assert "\n" not in line
    assert line.startswith(f"error: {csv.with_suffix('.json')}: is the JSON sidecar of walk.csv")
    assert f"read {csv} instead" in line
    assert "Accelerometer" not in line
    assert run_cli(command, csv).code == 0  # the CSV itself reads, with its sidecar


def test_a_sidecar_alone_says_what_it_is(tmp_path):
    side = tmp_path / "lonely.json"
    side.write_text(json.dumps(SIDECAR))
    with pytest.raises(RecordingError, match=r"lonely\.json: is the JSON sidecar of a pedsense "
                       r"simulation .*no CSV of its name \(lonely\.csv\) is beside it"):
        read_recording(side)
    for fmt in ("sensor-logger", "csv"):  # forcing a format does not read it as one either
        with pytest.raises(RecordingError, match="is the JSON sidecar"):
            read_recording(side, format=fmt)


def test_a_phyphox_simulation_sidecar_names_its_files(tmp_path):
    w = walk(duration_s=10)
    for i in (1, 2):
        (tmp_path / f"two_pedestrian_{i}.csv").write_text(generic_csv(w))
    side = tmp_path / "two.json"
    side.write_text(json.dumps({**SIDECAR, "files": ["two_pedestrian_1.csv",
                                                     "two_pedestrian_2.csv"]}))
    with pytest.raises(RecordingError) as exc:
        read_recording(side)
    msg = str(exc.value)
    assert "is the JSON sidecar of a pedsense simulation" in msg
    assert f"{tmp_path / 'two_pedestrian_1.csv'} or {tmp_path / 'two_pedestrian_2.csv'}" in msg


def test_a_sensor_logger_json_beside_a_csv_of_its_name_still_reads(tmp_path):
    w = walk(duration_s=10)
    (tmp_path / "rec.csv").write_text(generic_csv(w))  # not a pedsense CSV
    p = tmp_path / "rec.json"
    p.write_text(sensor_logger_json(w))
    assert read_recording(p).metadata["format"] == "sensor-logger"
