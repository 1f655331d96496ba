"""Bad input to scenarios, ``pedsense simulate`` and ``pedsense modes``: one line, exit 2,
nothing written (and nothing that was there lost)."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from clihelpers import files, one_line_error
from pedsense.errors import InputError
from pedsense.simulate import Scenario

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
WALK = EXAMPLES / "paper-walking.toml"
TWO = EXAMPLES / "two-pedestrians.toml"

WALKER = """
[simulation]
sample_rate_hz = 100.0
{simulation}
[[pedestrians]]
activity = "walking"
mass_kg = 60.0
{walker}
"""


def scenario_file(tmp_path: Path, simulation: str = "", walker: str = 'gait = "normal"',
                  bridge: str = "") -> Path:
    p = tmp_path / "scenario.toml"
    text = ("[bridge]\n" + bridge + "\n" if bridge else "") + WALKER.format(
        simulation=simulation, walker=walker)
    p.write_text(text, encoding="utf-8")
    return p


# ------------------------------------------------------------------ 1: bridge physics
def test_absurd_bridge_mass_in_a_scenario_names_the_key(tmp_path, run_cli):
    with pytest.raises(InputError, match=r"^scenario: bridge\.mass_per_length_kgm = 1e-300 kg/m is outside"):
        Scenario.from_dict({"bridge": {"mass_per_length_kgm": 1e-300},
                            "pedestrians": [{"activity": "walking"}]})
    sc = scenario_file(tmp_path, bridge="mass_per_length_kgm = 1e-300")
    before = files(tmp_path)
    one_line_error(run_cli("simulate", sc, "--out", tmp_path / "r.csv"), "mass_per_length_kgm")
    assert files(tmp_path) == before


@pytest.mark.parametrize("args, fragment", [
    (["--mass", "1e-300"], "--mass must be between 0.1 and 1e+07 kg/m"),  # the option, not
    (["--ei", "1e300"], "--ei must be between 1 and 1e+15 N m"),          # the scenario key
    (["--length", "1e-300"], "--length must be between 0.1 and 10000 m"),
    (["--length", "1e300"], "--length must be between 0.1 and 10000 m"),
    (["--elements", "100000"], "from 2 to 400, got 100000"),  # would be a 298 GB matrix
    (["--count", "0"], "--count must be at least 1, got 0"),
    (["--count", "-5"], "--count must be at least 1, got -5"),
])
def test_modes_refuses_impossible_requests(args, fragment, run_cli):
    one_line_error(run_cli("modes", *args, "--json"), fragment)


def test_modes_count_above_the_model_size_is_refused(run_cli):
    """--count 50 on 2 elements printed the 4 modes there are without a word."""
    import json

    one_line_error(run_cli("modes", "--elements", "2", "--count", "50", "--json"),
                   "a beam of 2 elements has 4 modes (2 per element); give --elements 25 or more")
    res = run_cli("modes", "--elements", "2", "--count", "4", "--json")
    assert res.code == 0 and len(json.loads(res.out)["frequencies_hz"]) == 4  # 4 free DOFs


# ------------------------------------------------------------------ 2: memory
@pytest.mark.parametrize("data, asked", [
    ({"simulation": {"time_step_s": 1e-12}, "pedestrians": [{"activity": "walking"}]}, "2.2e+13"),
    ({"simulation": {"duration_s": 1e9}, "pedestrians": [{"activity": "walking"}]}, "2e+12"),
    ({"simulation": {"time_step_s": 1e-5},  # the slowest walker at a fine step
      "pedestrians": [{"activity": "walking", "speed_mps": 0.1, "pacing_hz": 2.0}]}, "3.3e+07"),
    ({"pedestrians": [{"activity": "walking", "start_time_s": 1e7}]}, "2e+10"),
    ({"simulation": {"duration_s": 1e300}, "pedestrians": [{"activity": "standing"}]}, "2e+303"),
])
def test_records_too_big_for_memory_are_refused_with_what_was_asked(data, asked):
    with pytest.raises(InputError) as exc:
        Scenario.from_dict(data)
    msg = str(exc.value)
    assert f"is {asked} step samples, more than the limit of 20,000,000" in msg, msg


@pytest.mark.parametrize("walker, named", [
    ({"speed_mps": 1e-6, "pacing_hz": 2.0}, "speed_mps: Input should be greater than or equal to 0.1"),
    ({"speed_mps": 13.0, "pacing_hz": 2.0}, "speed_mps: Input should be less than or equal to 12"),
    ({"speed_mps": 1.5, "pacing_hz": 3.6}, "pacing_hz: Input should be less than or equal to 3.5"),
])
def test_a_walker_outside_the_model_ranges_is_refused(walker, named):
    """The scenario's ranges are the model's (model.limits, model.pedestrians), not copies."""
    with pytest.raises(InputError, match=named):
        Scenario.from_dict({"pedestrians": [{"activity": "walking", **walker}]})


def test_the_step_limit_is_at_the_documented_size():
    from pedsense.simulate.scenario import MAX_STEP_SAMPLES

    def sc(duration_s, peds=1):
        return {"simulation": {"duration_s": duration_s},
                "pedestrians": [{"activity": "standing"}] * peds}

    # 10 000 s of one pedestrian at 0.5 ms is exactly the limit; a second more, or two people, not
    assert MAX_STEP_SAMPLES == 20_000_000
    Scenario.from_dict(sc(10_000.0))
    with pytest.raises(InputError, match="for 1 pedestrian"):
        Scenario.from_dict(sc(10_001.0))
    with pytest.raises(InputError, match="for 2 pedestrian"):
        Scenario.from_dict(sc(10_000.0, peds=2))


def test_cli_refuses_a_tiny_time_step_before_allocating(tmp_path, run_cli):
    sc = scenario_file(tmp_path, simulation="time_step_s = 1e-12")
    before = files(tmp_path)
    one_line_error(run_cli("simulate", sc, "--out", tmp_path / "r.csv"),
                   "limit of 20,000,000", "until the last walker leaves")
    assert files(tmp_path) == before


# ------------------------------------------------------------------ 3, 6: non-finite options
@pytest.mark.parametrize("value", ["nan", "inf", "-inf"])
def test_non_finite_baseline_offset_is_refused(value, tmp_path, run_cli, recordings_dir):
    walk = recordings_dir / "oxford-step-counter/validation/user1_hand_1506421989895.csv"
    before = files(tmp_path)
    one_line_error(run_cli("simulate", WALK, "--out", tmp_path / "r.csv", "--gait-baseline", walk,
                           "--baseline-offset-s", value), "--baseline-offset-s must be a finite")
    assert files(tmp_path) == before


@pytest.mark.parametrize("value", ["nan", "inf"])
def test_non_finite_tilt_is_refused(value, tmp_path, run_cli):
    one_line_error(run_cli("simulate", WALK, "--out", tmp_path / "r.csv", "--format", "phyphox",
                           "--tilt-deg", value), "--tilt-deg must be a finite angle")
    assert files(tmp_path) == set()


# ------------------------------------------------------------------ 7: no pedestrians
def test_a_scenario_without_pedestrians_has_no_recording_to_write(tmp_path, run_cli):
    sc = tmp_path / "bridge.toml"
    sc.write_text("[simulation]\nduration_s = 5\n", encoding="utf-8")
    for fmt in ("pedsense", "phyphox"):
        one_line_error(run_cli("simulate", sc, "--out", tmp_path / "r.csv", "--format", fmt),
                       "no [[pedestrians]], so no phone recording for --out")
    one_line_error(run_cli("simulate", sc, "--details", tmp_path / "d.csv"),
                   "nothing for --details")
    assert files(tmp_path) == {"bridge.toml"}
    assert run_cli("simulate", sc, "--json").code == 0  # the sidecar (bridge truth) is fine


def test_a_scenario_without_pedestrians_can_write_bridge_details(tmp_path, run_cli):
    sc = tmp_path / "bridge.toml"
    sc.write_text("[simulation]\nduration_s = 5\nstations_m = [16.5]\n", encoding="utf-8")
    res = run_cli("simulate", sc, "--details", tmp_path / "d.csv")
    assert res.code == 0, res.err
    head = (tmp_path / "d.csv").read_text().splitlines()[0]
    assert head == "time_s,bridge_16.5m_displacement_m,bridge_16.5m_acceleration_mps2"


# ------------------------------------------------------------------ 8: colliding paths
@pytest.mark.parametrize("args, fragment", [
    (["--out", "x.json"], "--out x.json and the --out sidecar x.json are the same file"),
    (["--out", "a.csv", "--details", "a.csv"], "--out a.csv and --details a.csv are the same"),
    (["--out", "a.csv", "--details", "a.json"], "the --out sidecar a.json and --details a.json"),
    (["--out", "a.csv", "--details", "./sub/../a.json"], "are the same file"),
])
def test_colliding_output_paths_are_refused_and_nothing_is_lost(args, fragment, tmp_path,
                                                                  run_cli, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "sub").mkdir()
    for name in ("x.json", "a.csv", "a.json"):
        (tmp_path / name).write_text("keep me\n")
    one_line_error(run_cli("simulate", WALK, *args), fragment)
    assert files(tmp_path) == {"sub", "x.json", "a.csv", "a.json"}
    assert all((tmp_path / n).read_text() == "keep me\n" for n in ("x.json", "a.csv", "a.json"))


def test_details_colliding_with_a_per_pedestrian_file_is_refused(tmp_path, run_cli):
    # the phyphox names are only known to the writer: found after writing, before moving
    one_line_error(run_cli("simulate", TWO, "--out", tmp_path / "p.csv", "--format", "phyphox",
                           "--details", tmp_path / "p_pedestrian_2.csv"),
                   "would be written by both --out and --details")
    assert files(tmp_path) == set()


# ------------------------------------------------------------------ 9: nothing half-written
def test_out_that_is_a_folder_leaves_no_sidecar(tmp_path, run_cli):
    (tmp_path / "existing_dir").mkdir()
    one_line_error(run_cli("simulate", WALK, "--out", tmp_path / "existing_dir"),
                   "is a folder, not a file")
    assert files(tmp_path) == {"existing_dir"}


def test_a_per_pedestrian_file_that_is_a_folder_leaves_nothing(tmp_path, run_cli):
    (tmp_path / "p_pedestrian_1.csv").mkdir()
    one_line_error(run_cli("simulate", TWO, "--out", tmp_path / "p.csv", "--format", "phyphox"),
                   "p_pedestrian_1.csv is a folder, where --out writes a file")
    assert files(tmp_path) == {"p_pedestrian_1.csv"}


def test_details_under_a_file_is_refused_before_simulating(tmp_path, run_cli):
    (tmp_path / "afile").write_text("x")
    one_line_error(run_cli("simulate", WALK, "--out", tmp_path / "ok.csv",
                           "--details", tmp_path / "afile" / "d.csv"), "cannot create files in")
    assert files(tmp_path) == {"afile"}


@pytest.mark.skipif(not os.path.isdir("/proc/self"), reason="needs Linux /proc")
def test_unwritable_details_folder_leaves_no_recording(tmp_path, run_cli):
    one_line_error(run_cli("simulate", WALK, "--out", tmp_path / "new" / "ok.csv",
                           "--details", "/proc/nope/d.csv"), "cannot create the folder /proc/nope")
    assert files(tmp_path) == set()  # not even the folder made for --out


def test_a_failing_writer_leaves_nothing_new(tmp_path):
    from pedsense.cli.simulate import write_staged

    (tmp_path / "old.csv").write_text("old\n")

    def good(stage: Path) -> list[Path]:
        (stage / "old.csv").write_text("new\n")
        return [stage / "old.csv"]

    def bad(stage: Path) -> list[Path]:
        (stage / "half.csv").write_text("half")
        raise OSError(28, "No space left on device")

    from pedsense.errors import InputError

    # the error names who asked and where (a bare "[Errno 28]" until 2026-12-22)
    with pytest.raises(InputError, match=r"^b: cannot write into .*x/y \(No space left on device\)$"):
        write_staged([("a", tmp_path, good), ("b", tmp_path / "x" / "y", bad)])
    assert files(tmp_path) == {"old.csv"} and (tmp_path / "old.csv").read_text() == "old\n"
    assert write_staged([("a", tmp_path, good)]) == [tmp_path / "old.csv"]
    assert files(tmp_path) == {"old.csv"} and (tmp_path / "old.csv").read_text() == "new\n"


def test_good_outputs_still_land_where_asked(tmp_path, run_cli):
    res = run_cli("simulate", TWO, "--out", tmp_path / "new" / "r.csv",
                  "--details", tmp_path / "d.csv")
    assert res.code == 0, res.err
    assert files(tmp_path) == {"new", "new/r.csv", "new/r.json", "d.csv"}
    assert res.out.split() == ["wrote", str(tmp_path / "new" / "r.csv"), "wrote",
                               str(tmp_path / "new" / "r.json"), "wrote", str(tmp_path / "d.csv")]


def test_options_that_would_be_ignored_are_refused(tmp_path, run_cli):
    out = tmp_path / "walk.csv"
    one_line_error(run_cli("simulate", WALK, "--out", out, "--tilt-deg", "10"), "--format phyphox")
    one_line_error(run_cli("simulate", WALK, "--out", out, "--baseline-offset-s", "5"),
                   "--gait-baseline")
    assert files(tmp_path) == set()


@pytest.mark.parametrize("ped, fragment", [
    ({"activity": "walking", "gait": "normal", "start_time_s": 100.0},
     "pedestrians[0].start_time_s = 100 s is not before the record ends"),
    ({"activity": "jumping", "position_m": 9.9, "jump_start_s": 100.0},
     "pedestrians[0].jump_start_s = 100 s is not before the record ends"),
    ({"activity": "standing", "position_m": 0.0}, "pedestrians[0].position_m = 0.0 m is on a support"),
    ({"activity": "standing", "position_m": 33.0}, "is on a support"),
])
def test_a_scenario_whose_phone_records_nothing_is_refused(ped, fragment):
    """The bad-input audit (M2): these wrote an all-zero "recording" (or one without its
    jump) with exit 0."""
    from pedsense.errors import InputError
    from pedsense.simulate import Scenario

    with pytest.raises(InputError) as err:
        Scenario.from_dict({"simulation": {"duration_s": 5.0}, "pedestrians": [ped]})
    assert fragment in str(err.value) and "\n" not in str(err.value)


def test_a_scenario_starting_with_a_byte_order_mark_is_read(tmp_path, run_cli):
    """A Windows editor's UTF-8 BOM was 'invalid TOML (Invalid statement (at line 1, column 1))'."""
    plain = scenario_file(tmp_path, simulation="duration_s = 2.0")
    bom = tmp_path / "bom.toml"
    bom.write_bytes(b"\xef\xbb\xbf" + plain.read_bytes())
    assert Scenario.from_toml(bom) == Scenario.from_toml(plain)
    r = run_cli("simulate", bom, "--out", tmp_path / "r.csv")
    assert r.code == 0, r.err
    assert (tmp_path / "r.csv").is_file()


# ------------------------------------------------------------------ strict types
@pytest.mark.parametrize("data, fragment", [
    ({"bridge": {"length_m": "33"}}, "bridge.length_m: Input should be a valid number, got the "
                                     "string '33'"),                # the bad-input audit: accepted
    ({"bridge": {"length_m": True}}, "bridge.length_m: Input should be a valid number, got true"),
    ({"bridge": {"elements": True}}, "bridge.elements: Input should be a valid integer, got true"),
    ({"bridge": {"elements": "10"}}, "bridge.elements"),
    ({"bridge": {"damping_ratio": False}}, "bridge.damping_ratio"),
    ({"ambient": {"seed": "1"}}, "ambient.seed"),
    ({"ambient": {"force_std_N": True}}, "ambient.force_std_N"),
    ({"noise": {"level": "0.05"}}, "noise.level"),
    ({"simulation": {"duration_s": "5"}}, "simulation.duration_s"),
    ({"simulation": {"anti_alias": 1}}, "simulation.anti_alias: Input should be a valid boolean"),
    ({"simulation": {"stations_m": [True]}}, "simulation.stations_m[0]"),
    ({"pedestrians": [{"activity": "walking", "mass_kg": "60"}]}, "pedestrians[0].mass_kg"),
    ({"pedestrians": [{"activity": "walking", "direction": True}]},
     "pedestrians[0].direction: Input should be 1 or -1, got true"),
    ({"pedestrians": [{"activity": "walking", "force_harmonics": [[True, 0.0]]}]},
     "pedestrians[0].force_harmonics[0][0]"),
    ({"pedestrians": [{"activity": "jumping", "jumps": True}]}, "pedestrians[0].jumps"),
])
def test_scenario_values_of_the_wrong_type_are_refused_not_coerced(data, fragment):
    data = {"simulation": {"duration_s": 5.0, **data.get("simulation", {})},
            **{k: v for k, v in data.items() if k != "simulation"}}
    data.setdefault("pedestrians", [{"activity": "standing"}])
    with pytest.raises(InputError) as exc:
        Scenario.from_dict(data)
    assert fragment in str(exc.value)


def test_a_string_length_in_a_toml_file_is_refused_in_one_line(tmp_path, run_cli):
    sc = scenario_file(tmp_path, bridge='length_m = "33"')
    before = files(tmp_path)
    one_line_error(run_cli("simulate", sc, "--out", tmp_path / "r.csv"),
                   "bridge.length_m: Input should be a valid number, got the string '33'")
    assert files(tmp_path) == before


def test_whole_numbers_are_still_fine_where_real_numbers_are_expected():
    ints = Scenario.from_dict({
        "bridge": {"length_m": 33, "flexural_rigidity_Nm2": 1389000000, "mass_per_length_kgm": 224,
                   "damping_ratio": 0, "element_stiffness_factors": [1] * 10},
        "ambient": {"force_std_N": 1}, "noise": {"level": 0},
        "simulation": {"duration_s": 5, "sample_rate_hz": 100, "stations_m": [10]},
        "pedestrians": [{"activity": "walking", "mass_kg": 60, "pacing_hz": 2, "speed_mps": 1,
                         "force_harmonics": [[0, 0], [1, 2]], "direction": -1}],
    })
    assert ints.bridge.length_m == 33.0 and isinstance(ints.bridge.length_m, float)
    assert ints.pedestrians[0].force_harmonics == [(0.0, 0.0), (1.0, 2.0)]
    # and a scenario's own dump (lists for the harmonic pairs) validates again
    assert Scenario.from_dict(ints.to_dict()) == ints


def test_every_shipped_scenario_and_the_studies_own_still_load():
    from pedsense.crowd.validate import draw_trial
    from pedsense.signal.validate import draw_case
    from pedsense.studies import sweep as sweep_mod
    from pedsense.studies.scenarios import ACTIVITIES, paper_scenario
    from pedsense.studies.table3 import table3_scenario

    shipped = sorted(p.name for p in EXAMPLES.glob("*.toml"))
    # (a wrong EXAMPLES path loaded nothing, and passed)
    assert {"paper-walking.toml", "two-pedestrians.toml"} <= set(shipped)
    for name in shipped:
        Scenario.from_toml(EXAMPLES / name)
    sweep = sweep_mod.load_sweep(Path(sweep_mod.__file__).parent / "example_sweep.toml")
    assert len(sweep.cases) > 1
    for i in range(len(sweep.cases)):
        Scenario.from_dict(sweep.scenario_dict(i))
    for activity in ACTIVITIES:
        paper_scenario(activity)
        table3_scenario(activity)
    for case in range(20):
        Scenario.from_dict(draw_case(0, case))
    for d in draw_trial(0, 0, 20)[1]:
        Scenario.from_dict(d)


# ------------------------------------------------------------------ sample rate
@pytest.mark.parametrize("rate", [4.99, 1.0, 0.01, 5000.1])
def test_a_sample_rate_pedsense_could_not_read_back_is_refused(rate):
    """The pedsense CSV reader takes 5 Hz to 5 kHz: a 1 Hz simulation wrote a file that
    pedsense then refused (or, before that, read as an implausible record)."""
    with pytest.raises(InputError, match=r"^scenario: simulation\.sample_rate_hz: .* Hz is "
                                         r"outside 5 to 5000 Hz"):
        Scenario.from_dict({"simulation": {"duration_s": 10.0, "sample_rate_hz": rate},
                            "pedestrians": [{"activity": "standing"}]})


@pytest.mark.parametrize("rate, duration", [(5.0, 10.0), (5000.0, 0.5)])
def test_the_sample_rate_limits_are_written_and_read_back(tmp_path, run_cli, rate, duration):
    from pedsense.recordings.pedsense_csv import read_pedsense_csv

    sc = tmp_path / "edge.toml"
    sc.write_text(f"[simulation]\nduration_s = {duration}\nsample_rate_hz = {rate}\n"
                  "[[pedestrians]]\nactivity = \"standing\"\n")
    r = run_cli("simulate", sc, "--out", tmp_path / "edge.csv")
    assert r.code == 0, r.err
    rec, = read_pedsense_csv(tmp_path / "edge.csv")
    assert rec.sample_rate_hz == pytest.approx(rate, rel=1e-6)


def test_a_record_of_fewer_than_two_samples_is_still_refused():
    with pytest.raises(InputError, match="cannot resolve a 0.3 s record"):
        Scenario.from_dict({"simulation": {"duration_s": 0.3, "sample_rate_hz": 5.0},
                            "pedestrians": [{"activity": "standing"}]})
