"""Scenario validation, several pedestrians, and the simulate / modes commands."""

import json
from pathlib import Path

import numpy as np
import pytest

from pedsense.errors import InputError
from pedsense.recordings.io import read_recording
from pedsense.recordings.pedsense_csv import read_pedsense_csv
from pedsense.simulate import Scenario, simulate

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


@pytest.mark.parametrize(
    "data, fragment",
    [
        ({"pedestrians": [{"activity": "walking", "mass_kg": -60}]}, "pedestrians[0].mass_kg"),
        ({"pedestrians": [{"activity": "standing", "position_m": 40}],
          "simulation": {"duration_s": 5}}, "off the 33.0 m span"),
        ({"pedestrians": [{"activity": "running"}]}, "unknown activity 'running'"),
        ({"bridge": {"lenght_m": 30}}, "bridge.lenght_m: unknown key"),
        ({"pedestrians": [{"activity": "walking"}], "simulation": {"sample_rate_hz": 100,
          "time_step_s": 0.02}}, "longer than the output interval"),
        ({"pedestrians": [{"activity": "standing"}]}, "duration_s is required"),
        ({"pedestrians": [{"activity": "standing"}], "simulation": {"duration_s": 0.3,
          "sample_rate_hz": 5.0}}, "cannot resolve a 0.3 s record"),
        ({"pedestrians": [{"activity": "standing"}], "simulation": {"duration_s": 0.5,
          "sample_rate_hz": 2.0}}, "outside 5 to 5000 Hz"),
        ({"pedestrians": [{"activity": "walking", "pacing_hz": 2.0}]}, "give both pacing_hz"),
        ({"pedestrians": [{"activity": "walking"}], "bridge": {"damping_ratio": 1.5}},
         "bridge.damping_ratio"),
    ],
)
def test_bad_scenarios_name_the_key(data, fragment):
    with pytest.raises(InputError) as exc:
        Scenario.from_dict(data)
    assert fragment in str(exc.value)


def test_toml_example_loads_and_defaults_to_one_crossing():
    sc = Scenario.from_toml(EXAMPLES / "paper-walking.toml")
    assert sc.resolved_duration_s() == pytest.approx(22.0)
    assert sc.resolved_time_step_s() == (pytest.approx(5e-4), 20)


def test_several_pedestrians_each_with_own_activity():
    sc = Scenario.from_dict({
        "simulation": {"duration_s": 20.0},
        "pedestrians": [
            {"activity": "standing", "mass_kg": 60, "position_m": 9.9},
            {"activity": "walking", "mass_kg": 80, "gait": "fast", "start_time_s": 2.0},
            {"activity": "walking", "mass_kg": 50, "gait": "slow", "direction": -1},
            {"activity": "jumping", "mass_kg": 70, "position_m": 20.0, "jump_start_s": 5.0},
        ],
    })
    sim = simulate(sc)
    assert sim.pedestrian_acceleration_mps2.shape == (4, 2000)
    pos = sim.pedestrian_position_m
    assert np.all(np.isnan(pos[1, sim.time_s < 2.0]))  # not on the span yet
    assert np.nanmax(pos[1]) == pytest.approx(33.0, abs=0.03)  # 2.2 m/s leaves at 17 s
    assert np.all(np.isnan(pos[1, sim.time_s > 17.01]))
    assert pos[2, 0] == pytest.approx(33.0) and np.nanmin(pos[2]) < 12.0  # walks the other way
    # the fixed pedestrians' coupled frequencies are reported; walkers' are not constant
    assert len(sim.truth["coupled_frequencies_hz"]) == 3
    # a jump at 5 s is felt by everyone on the bridge
    a0 = sim.pedestrian_acceleration_mps2[0]
    assert np.abs(a0[(sim.time_s > 5) & (sim.time_s < 6)]).max() > 5 * np.abs(a0[sim.time_s < 4]).max()
    # coupled and iterative still agree with four bodies
    it = simulate(Scenario.from_dict({**sc.to_dict(), "simulation": {"duration_s": 20.0,
                                      "solver": "iterative", "tolerance_N": 1e-8}}))
    diff = it.pedestrian_acceleration_mps2 - sim.pedestrian_acceleration_mps2
    assert np.abs(diff).max() < 1e-6 * np.abs(sim.pedestrian_acceleration_mps2).max()


def test_simulation_is_reproducible_and_step_independent_ambient():
    d = {"simulation": {"duration_s": 5.0}, "pedestrians": [{"activity": "standing"}]}
    a = simulate(Scenario.from_dict(d)).pedestrian_acceleration_mps2
    b = simulate(Scenario.from_dict(d)).pedestrian_acceleration_mps2
    np.testing.assert_array_equal(a, b)
    d2 = {**d, "simulation": {"duration_s": 5.0, "time_step_s": 2.5e-4}}
    c = simulate(Scenario.from_dict(d2)).pedestrian_acceleration_mps2
    # same ambient realisation: halving the step changes the answer only by integration error
    # (compared over the first second: over longer spans the undamped 32 Hz mode's tiny
    # Newmark frequency error accumulates into phase drift, as it physically should)
    first = slice(0, 100)
    assert np.sqrt(np.mean((a - c)[:, first] ** 2)) < 0.03 * np.sqrt(np.mean(a[:, first] ** 2))
    spec_a = np.abs(np.fft.rfft(a[0]))[:100]  # 0-20 Hz
    spec_c = np.abs(np.fft.rfft(c[0]))[:100]
    assert spec_c.sum() == pytest.approx(spec_a.sum(), rel=0.02)


def test_measurement_noise_eq10():
    d = {"simulation": {"duration_s": 22.0}, "pedestrians": [{"activity": "standing"}],
         "noise": {"level": 0.2, "seed": 3}}
    sim = simulate(Scenario.from_dict(d))
    clean = sim.pedestrian_acceleration_clean_mps2[0]
    noise = sim.pedestrian_acceleration_mps2[0] - clean
    assert np.std(noise) == pytest.approx(0.2 * np.std(clean), rel=0.05)


def test_cli_simulate_writes_csv_and_sidecar(run_cli, tmp_path):
    out = tmp_path / "rec.csv"
    r = run_cli("simulate", EXAMPLES / "two-pedestrians.toml", "--out", out)
    assert r.code == 0, r.err
    header = out.read_text().splitlines()[0]
    assert header == "time_s,pedestrian_1_acceleration_mps2,pedestrian_2_acceleration_mps2"
    side = json.loads(out.with_suffix(".json").read_text())
    assert side["truth"]["bridge_frequencies_hz"][0] == pytest.approx(3.5919, abs=1e-4)
    assert side["scenario"]["pedestrians"][1]["activity"] == "walking"
    recs = read_pedsense_csv(out)
    assert len(recs) == 2 and recs[1].metadata["activity"] == "walking"
    assert recs[0].sample_rate_hz == pytest.approx(100.0)
    rec = read_recording(out, column="pedestrian_1_acceleration_mps2")
    assert rec.metadata["position_m"] == 9.9


def test_cli_simulate_json_and_phyphox(run_cli, tmp_path):
    r = run_cli("simulate", EXAMPLES / "paper-walking.toml", "--json")
    assert r.code == 0
    side = json.loads(r.out)
    assert side["pedestrians"][0]["pacing_hz"] == 2.0
    out = tmp_path / "walk.csv"
    r = run_cli("simulate", EXAMPLES / "paper-walking.toml", "--out", out, "--format", "phyphox")
    assert r.code == 0, r.err
    lines = out.read_text().splitlines()
    assert lines[0].startswith('"Time (s)","Acceleration x (m/s^2)"')
    az = np.array([float(x.split(",")[3]) for x in lines[1:]])
    assert az.mean() == pytest.approx(9.81, abs=0.01)


def test_cli_bad_scenario_is_one_line_exit_2(run_cli, tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text('[[pedestrians]]\nactivity = "standing"\nmass_kg = -3\n[simulation]\nduration_s = 2\n')
    out = tmp_path / "x.csv"
    r = run_cli("simulate", bad, "--out", out)
    assert r.code == 2
    assert r.err.count("\n") == 1 and "mass_kg" in r.err
    assert not out.exists()  # nothing written half-way
    r = run_cli("simulate", tmp_path / "missing.toml", "--json")
    assert r.code == 2 and f"{tmp_path / 'missing.toml'}: no such scenario file" in r.err, r.err
    (tmp_path / "junk.toml").write_bytes(b"\x00\xff\xfe garbage")
    r = run_cli("simulate", tmp_path / "junk.toml", "--json")
    assert r.code == 2 and r.err.count("\n") == 1
    assert "junk.toml: not a text (TOML) file" in r.err, r.err


def test_cli_modes(run_cli):
    r = run_cli("modes", "--length", "33", "--ei", "1.389e9", "--mass", "224", "--elements", "10",
                "--json")
    assert r.code == 0
    f = json.loads(r.out)["frequencies_hz"]
    assert f[:3] == pytest.approx([3.593, 14.373, 32.353], rel=5e-4)
    r = run_cli("modes", "--length", "-3", "--json")
    assert r.code == 2 and "--length" in r.err


@pytest.mark.parametrize("args, says", [
    (("--length", "-3"), "--length must be between 0.1 and 10000 m, got -3"),
    (("--ei", "0"), "--ei must be between"),
    (("--mass", "nan"), "--mass must be between"),
    (("--elements", "1"), "--elements must be from 2 to 400, got 1"),
    (("--length", "1e4", "--ei", "1", "--mass", "1e7"), "--length, --ei and --mass: L = 10000 m"),
    (("--count", "50"), "a beam of 10 elements has 20 modes (2 per element); give --elements 25"),
    (("--count", "801", "--elements", "400"), "at most 800 with --elements 400"),
])
def test_cli_modes_errors_name_the_options(run_cli, args, says):
    """They named the scenario's keys (bridge.elements, bridge.length_m), and --count 50 printed
    20 modes without a word."""
    from clihelpers import one_line_error

    r = run_cli("modes", *args)
    one_line_error(r, says)
    assert "bridge." not in r.err


def test_cli_modes_count_up_to_two_per_element(run_cli):
    r = run_cli("modes", "--count", "20", "--json")
    assert r.code == 0, r.err
    d = json.loads(r.out)
    assert len(d["frequencies_hz"]) == len(d["analytic_frequencies_hz"]) == 20


def test_cli_simulate_details_has_positions_forces_and_stations(run_cli, tmp_path):
    det = tmp_path / "details.csv"
    r = run_cli("simulate", EXAMPLES / "paper-walking.toml", "--details", det)
    assert r.code == 0, r.err
    lines = det.read_text().splitlines()
    names = lines[0].split(",")
    assert names == ["time_s", "pedestrian_1_position_m", "pedestrian_1_contact_force_N",
                     "bridge_9.9m_displacement_m", "bridge_9.9m_acceleration_mps2",
                     "bridge_16.5m_displacement_m", "bridge_16.5m_acceleration_mps2"]
    mid = [float(x) for x in lines[1101].split(",")]  # t = 11 s: mid-span
    assert mid[1] == pytest.approx(16.5, abs=0.02)
    assert 0.5 * 60 * 9.81 < mid[2] < 1.6 * 60 * 9.81  # walking force around the weight
    assert mid[5] < 0  # the bridge sags under the walker (upward positive)


def test_cli_usage_errors_exit_2(run_cli):
    r = run_cli("simulate", EXAMPLES / "paper-walking.toml")  # no output requested
    assert r.code == 2 and "give --out FILE.csv, --details FILE.csv and/or --json" in r.err, r.err
    r = run_cli("simulate", EXAMPLES / "paper-walking.toml", "--json", "--format", "xml")
    assert r.code == 2 and "--format must be 'pedsense' or 'phyphox', got 'xml'" in r.err, r.err
    r = run_cli("no-such-command")
    assert r.code == 2 and "No such command 'no-such-command'" in r.err, r.err


def test_phyphox_export_goes_through_the_ingest_path(run_cli, tmp_path):
    out = tmp_path / "tilted.csv"
    assert run_cli("simulate", EXAMPLES / "paper-walking.toml", "--out", out, "--format",
                   "phyphox", "--tilt-deg", "30").code == 0
    r = run_cli("identify", out, "--json")
    assert r.code == 0, r.err
    d = json.loads(r.out)
    assert d["pacing_hz"] == pytest.approx(2.0, rel=0.01)
    # the tilted phone's vertical is recovered well enough to find modes 2 and 3
    assert any(abs(f - 14.369) < 0.05 for f in d["bridge_frequencies_hz"])
    assert any(abs(f - 32.344) < 0.1 for f in d["bridge_frequencies_hz"])
