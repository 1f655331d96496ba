"""Bad input to ``pedsense sweep`` and ``pedsense reproduce``: one line, exit 2, nothing written."""

from __future__ import annotations

import math
import tomllib
from pathlib import Path

import pytest

from clihelpers import files, one_line_error
from pedsense.errors import InputError
from pedsense.studies.sweep import parse_sweep

BASE = """
[simulation]
duration_s = 12.0
[[pedestrians]]
activity = "standing"
mass_kg = 60
position_m = 9.9
"""


def sweep(table: dict) -> dict:
    d = tomllib.loads(BASE)
    d["sweep"] = table
    return d


# ------------------------------------------------------------------ sweep draws
@pytest.mark.parametrize("spec, fragment", [
    ({"integers": [2, 1e30]}, "beyond 64-bit integers"),
    ({"integers": [2, 2**63 - 1]}, "beyond 64-bit integers"),  # hi + 1 would overflow
    ({"integers": [math.nan, 5]}, "needs finite numbers"),
    ({"integers": [0, 10**400]}, "needs finite numbers"),  # TOML integers are unbounded
    ({"integers": [2.5, 5.5]}, "needs whole-number bounds, got [2.5, 5.5]"),
    ({"uniform": [math.nan, 40]}, "needs finite numbers"),
    ({"uniform": [20, math.inf]}, "needs finite numbers"),
    ({"uniform": [-1e308, 1e308]}, "too wide to draw from"),
    ({"uniform": [40, 20]}, "upper bound below lower bound"),
    ({"loguniform": [1, math.inf]}, "needs finite numbers"),
    ({"normal": [math.nan, 1]}, "needs finite numbers"),
])
def test_bad_random_bounds_name_the_key(spec, fragment):
    with pytest.raises(InputError) as exc:
        parse_sweep(sweep({"random": {"ambient.seed": spec}, "draws": 2}))
    assert "sweep.random.'ambient.seed'" in str(exc.value) and fragment in str(exc.value)


def test_whole_number_float_bounds_are_fine_and_inclusive():
    spec = parse_sweep(sweep({"random": {"ambient.seed": {"integers": [2.0, 3.0]}}, "draws": 40}))
    assert {c["ambient.seed"] for c in spec.cases} == {2, 3}


def test_the_case_limit_is_checked_before_drawing():
    # 10^10 draws would need 80 GB for the draws alone
    with pytest.raises(InputError, match=r"expands to 10000000000 cases \(limit 100000\)"):
        parse_sweep(sweep({"random": {"ambient.seed": {"integers": [0, 5]}},
                           "draws": 10_000_000_000}))
    # a grid product too: 7 lists of 10 are 10^7 combinations, refused before expanding
    grid = {f"pedestrians.0.label.{i}": list(range(10)) for i in range(7)}
    with pytest.raises(InputError, match="expands to 10000000 cases"):
        parse_sweep(sweep({"grid": grid}))


def test_an_unphysical_grid_value_is_caught_before_any_case_runs():
    with pytest.raises(InputError, match=r"case 1: bridge\.mass_per_length_kgm = 1e-300 kg/m"):
        parse_sweep(sweep({"grid": {"bridge.mass_per_length_kgm": [224, 1e-300]}}))


def test_cli_sweep_results_path_that_is_a_folder_is_refused_before_running(tmp_path, run_cli,
                                                                           monkeypatch):
    import pedsense.studies.sweep as sw

    monkeypatch.setattr(sw, "run_sweep", lambda *a, **k: pytest.fail("the sweep ran"))
    p = tmp_path / "s.toml"
    p.write_text(BASE + '[sweep]\ngrid = { "ambient.seed" = [1, 2] }\n', encoding="utf-8")
    (tmp_path / "r.csv").mkdir()
    one_line_error(run_cli("sweep", p, "--out", tmp_path / "r.csv"), "is a folder")
    (tmp_path / "s_results.csv").mkdir()
    one_line_error(run_cli("sweep", p), "s_results.csv is a folder")


# ------------------------------------------------------------------ reproduce
@pytest.mark.parametrize("folder", ["fig4_time.csv", "fig4.png"])
def test_reproduce_refuses_a_folder_where_a_study_file_goes(folder, tmp_path, run_cli):
    (tmp_path / folder).mkdir()
    one_line_error(run_cli("reproduce", "fig4", "--out", tmp_path),
                   f"{folder} is a folder, where reproduce writes a file")
    assert files(tmp_path) == {folder}  # no fig4.png, no .fig4.<pid>.tmp.png


def test_reproduce_all_refuses_a_folder_named_like_the_report(tmp_path, run_cli):
    (tmp_path / "report.html").mkdir()
    one_line_error(run_cli("reproduce", "all", "--out", tmp_path), "report.html is a folder")
    assert files(tmp_path) == {"report.html"}


def test_reproduce_leaves_unrelated_folders_alone(tmp_path, run_cli):
    (tmp_path / "fig11_old_runs").mkdir()  # no file type: not a study file
    res = run_cli("reproduce", "fig11", "--out", tmp_path)
    assert res.code == 0, res.err
    assert files(tmp_path) == {"fig11_old_runs", "fig11.png", "fig11_force.csv", "fig11.json"}
    assert f"wrote {tmp_path / 'fig11.png'}," in res.out


def test_a_study_failing_half_way_leaves_nothing(tmp_path, run_cli, monkeypatch):
    from pedsense.studies import registry

    (tmp_path / "fig4.png").write_text("from an earlier run")

    def half_study(out, seed=0, progress=None):
        (Path(out) / "fig4.png").write_bytes(b"new")
        (Path(out) / ".fig4.123.tmp.png").write_bytes(b"partial")
        raise OSError(28, "No space left on device")

    monkeypatch.setitem(registry.STUDIES, "fig4", half_study)
    for out in (tmp_path / "new", tmp_path):
        res = run_cli("reproduce", "fig4", "--out", out)
        # the error is the last line (a progress bar, drawn on a terminal only, may precede it)
        assert res.code == 2 and res.err.strip().splitlines()[-1] == (
            f"error: reproduce fig4: cannot write into {out} (No space left on device)"), res.err
        assert res.err.count("error") == 1
    assert files(tmp_path) == {"fig4.png"}
    assert (tmp_path / "fig4.png").read_text() == "from an earlier run"


# ------------------------------------------------------------------ gait baseline without a walker
STANDING_ONLY = "[simulation]\nduration_s = 5.0\n" + BASE.split("\n", 3)[3]


def test_gait_baseline_library_message_names_its_parameter_not_a_flag(tmp_path):
    """GUIDE §2: the library knows nothing of the CLI, so its message names its own parameter
    (it said "--gait-baseline applies to ...", a flag an API caller never gave)."""
    from pedsense.simulate import Scenario
    from pedsense.studies.gait_baseline import simulate_with_baseline

    base = tmp_path / "walk.csv"
    base.write_text("")  # never read: the scenario is refused first
    sc = Scenario.from_dict(tomllib.loads(STANDING_ONLY))
    with pytest.raises(InputError) as e:
        simulate_with_baseline(sc, base)
    msg = str(e.value)
    assert "baseline_path" in msg and "walking pedestrians" in msg and "--" not in msg, msg


def test_simulate_gait_baseline_without_a_walker_names_the_flag(tmp_path, run_cli):
    scen = tmp_path / "stand.toml"
    scen.write_text(STANDING_ONLY)
    base = tmp_path / "walk.csv"
    base.write_text("")
    out = tmp_path / "s.csv"
    res = run_cli("simulate", scen, "--out", out, "--gait-baseline", base)
    one_line_error(res, "--gait-baseline applies to walking pedestrians", str(scen))
    assert "baseline_path" not in res.err
    assert files(tmp_path) == {"stand.toml", "walk.csv"}
