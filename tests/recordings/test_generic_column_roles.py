"""A generic CSV's header decides which columns are acceleration: a column whose name says it
is something else (a position, a force, a displacement ...) is never read as one.

Before, a header that named no axes made the reader take the first three float columns, so a
``pedsense simulate --details`` file was read as position, force and displacement, in m/s^2,
and ``identify`` reported "bridge frequencies" of 3.14, 4.02 and 14.25 Hz (truth 3.56, 14.35).
"""

from __future__ import annotations

import json

import numpy as np
import pytest

from pedsense.errors import RecordingError
from pedsense.recordings import read_recording
from pedsense.recordings.generic_csv import column_role
from pedsense.recordings.writers import write_details_csv

DETAILS = ["pedestrian_1_position_m", "pedestrian_1_contact_force_N",
           "bridge_9.9m_displacement_m", "bridge_9.9m_acceleration_mps2"]

STAND = """
[bridge]
length_m = 33.0
flexural_rigidity_Nm2 = 1.389e9
mass_per_length_kgm = 224.0
elements = 10
damping_ratio = 0.005
[ambient]
force_std_N = 1.0
seed = 1
[simulation]
sample_rate_hz = 100.0
duration_s = 20.0
stations_m = [{stations}]
[[pedestrians]]
activity = "standing"
mass_kg = 70.0
position_m = 9.9
"""


def _table(tmp_path, header: list[str], n: int = 1500, name: str = "t.csv", ints=()):
    """A CSV: ``time_s`` at 100 Hz and one column per name, each a different signal."""
    rng = np.random.default_rng(3)
    t = np.arange(n) / 100.0
    cols = {h: (np.arange(n, dtype=float) if h in ints else rng.normal(0.0, 0.1 + k, n))
            for k, h in enumerate(header)}
    p = tmp_path / name
    write_details_csv(p, t, cols)
    return p, cols


def test_a_details_file_is_read_as_its_one_acceleration_column(tmp_path):
    p, cols = _table(tmp_path, DETAILS)
    rec = read_recording(p)
    assert rec.metadata["columns"]["acceleration"] == ["bridge_9.9m_acceleration_mps2"]
    assert rec.metadata["vertical_method"].startswith("given vertical column")
    want = cols["bridge_9.9m_acceleration_mps2"]
    assert np.allclose(rec.acceleration_mps2, want, rtol=1e-8, atol=1e-12)  # no gravity in it
    (note,) = rec.metadata["notes"]
    assert "read bridge_9.9m_acceleration_mps2 as the vertical acceleration" in note
    for left_out in DETAILS[:3]:
        assert left_out in note
    # the library names read_recording's parameter; `pedsense identify` shows it as --column
    assert note.endswith("(choose others with column=)") and "--" not in note, note


def test_identify_on_a_simulated_details_file_finds_the_bridge(tmp_path, run_cli):
    toml = tmp_path / "stand.toml"
    toml.write_text(STAND.format(stations="9.9"))
    out, details = tmp_path / "stand.csv", tmp_path / "stand_details.csv"
    assert run_cli("simulate", toml, "--out", out, "--details", details).code == 0
    truth = json.loads(out.with_suffix(".json").read_text())["truth"]["coupled_frequencies_hz"]
    res = run_cli("identify", details, "--activity", "deck", "--json")
    assert res.code == 0, res.err
    d = json.loads(res.out)
    found = d["bridge_frequencies_hz"]
    # before: 3.14, 4.02, 14.25 Hz from position, force and displacement read as x, y, z
    assert found[0] == pytest.approx(truth[0], rel=0.01), found
    assert any(abs(f - truth[1]) < 0.01 * truth[1] for f in found), found
    assert not any(abs(f - 3.14) < 0.05 or abs(f - 4.02) < 0.05 for f in found), found
    assert any("bridge_9.9m_acceleration_mps2" in n for n in d["notes"]), d["notes"]


def test_two_stations_are_refused_naming_them(tmp_path, run_cli):
    header = DETAILS + ["bridge_16.5m_displacement_m", "bridge_16.5m_acceleration_mps2"]
    p, _ = _table(tmp_path, header, name="two.csv")
    res = run_cli("inspect", p)
    assert res.code == 2
    line = res.err.strip()
    assert "\n" not in line
    assert "cannot tell which column is the acceleration" in line
    assert "bridge_9.9m_acceleration_mps2, bridge_16.5m_acceleration_mps2" in line
    assert "pedestrian_1_position_m" in line and "choose with --column" in line
    res = run_cli("inspect", p, "--column", "bridge_16.5m_acceleration_mps2", "--json")
    assert res.code == 0, res.err
    assert json.loads(res.out)["vertical_method"].startswith("given vertical column")


@pytest.mark.parametrize("header,named", [
    (["x (m)", "y (m)", "z (m)"], "x (m), y (m), z (m)"),            # positions in metres
    (["ax", "ay", "pressure"], "ax, ay"),                             # only two axes
    (["position_m"], "position_m"),
    (["gravity_x", "gravity_y", "gravity_z"], "gravity_x, gravity_y, gravity_z"),
    (["lat", "lon", "speed"], "lat, lon"),
    (["velocity_x", "velocity_y", "velocity_z"], "velocity_x, velocity_y, velocity_z"),
])
def test_a_header_that_names_no_acceleration_is_refused(tmp_path, header, named):
    p, _ = _table(tmp_path, header)
    with pytest.raises(RecordingError) as exc:
        read_recording(p)
    msg = str(exc.value)
    assert "cannot tell which column is the acceleration" in msg
    assert msg.endswith("; choose with column=") and "--" not in msg, msg
    assert named in msg


@pytest.mark.parametrize("header,expected,ints", [
    (["ax", "ay", "az"], ["ax", "ay", "az"], ()),
    (["col1", "col2", "col3"], ["col1", "col2", "col3"], ()),          # names say nothing
    (["accX_raw", "accY_raw", "accZ_raw"], ["accX_raw", "accY_raw", "accZ_raw"], ()),
    (["gyro_x", "gyro_y", "gyro_z", "acc_x", "acc_y", "acc_z"], ["acc_x", "acc_y", "acc_z"], ()),
    (["steps", "v1", "v2", "v3"], ["v1", "v2", "v3"], ("steps",)),   # a counter is skipped
    (["acc_vertical (m/s^2)", "temperature (°C)"], ["acc_vertical (m/s^2)"], ()),
    (["az", "foo"], ["az"], ()),
])
def test_headers_that_name_the_acceleration_still_read(tmp_path, header, expected, ints):
    p, _ = _table(tmp_path, header, ints=ints)
    assert read_recording(p).metadata["columns"]["acceleration"] == expected


@pytest.mark.parametrize("name,role", [
    ("bridge_9.9m_acceleration_mps2", "acceleration"),
    ("Acceleration x (m/s^2)", "acceleration"),
    ("x (g)", "acceleration"),
    ("az", "acceleration"),
    ("accelerationIncludingGravity_x", "acceleration"),
    ("pedestrian_1_position_m", "other"),
    ("pedestrian_1_contact_force_N", "other"),
    ("bridge_9.9m_displacement_m", "other"),
    ("vertical_displacement_m", "other"),
    ("angular_acceleration", "other"),
    ("acc_accuracy", "other"),
    ("x (m)", "other"),
    ("gravity_z", "other"),
    ("col3", "unnamed"),
    ("", "unnamed"),
])
def test_column_role(name, role):
    assert column_role(name) == role
