"""A phyphox-like header whose x/y/z columns are not an acceleration is no phyphox export."""

import numpy as np
import pytest

from pedsense.errors import RecordingError
from pedsense.recordings import detect_format, read_recording
from pedsense.recordings.generic_csv import acceleration_unit_kind
from pedsense.recordings.phyphox import looks_like_phyphox_header


def _write(path, header: str, z_offset: float = 9.81) -> None:
    t = np.arange(0, 20, 0.01)
    rows = [header] + [f"{ti:.2f},{np.sin(ti):.5f},{np.cos(ti):.5f},"
                       f"{z_offset + 0.01 * np.sin(20 * ti):.5f}" for ti in t]
    path.write_text("\n".join(rows) + "\n")


@pytest.mark.parametrize("unit, kind", [("m/s^2", "mps2"), ("m/s²", "mps2"), ("M/S^2", "mps2"),
                                        ("m s^-2", "mps2"), ("g", "g"), ("m/s", None),
                                        ("m", None), ("µT", None), ("deg", None)])
def test_acceleration_units(unit, kind):
    assert acceleration_unit_kind(unit) == kind


@pytest.mark.parametrize("header", ["time (s),x (m),y (m),z (m)", "Time (s),X (µT),Y (µT),Z (µT)"])
def test_positions_or_a_magnetometer_are_not_read_as_acceleration(tmp_path, header):
    assert not looks_like_phyphox_header(header.split(","))
    p = tmp_path / "other.csv"
    _write(p, header)
    assert detect_format(p) == "csv"
    with pytest.raises(RecordingError, match="cannot tell which column is the acceleration"):
        read_recording(p)
    with pytest.raises(RecordingError, match=r"x/y/z columns are in '(m|µT)', not an "
                                             r"acceleration unit"):
        read_recording(p, format="phyphox")


def test_multi_sensor_acceleration_header_still_phyphox(tmp_path):
    p = tmp_path / "acc.csv"
    _write(p, "Time (s),X (m/s^2),Y (m/s^2),Z (m/s^2)")
    assert detect_format(p) == "phyphox"
    rec = read_recording(p)
    assert rec.n_samples == 2000 and rec.sample_rate_hz == pytest.approx(100.0)
