"""``pedsense identify walk.csv --json > walk.json`` overwrites the simulation's sidecar: the
error says so instead of a JSON parser's "Expecting value"."""

import json

from clihelpers import one_line_error


def _simulated(run_cli, tmp_path):
    scenario = tmp_path / "s.toml"
    scenario.write_text('[simulation]\nduration_s = 8.0\n\n[[pedestrians]]\nactivity = "standing"\n'
                        "mass_kg = 60\nposition_m = 9.9\n")
    out = tmp_path / "walk.csv"
    r = run_cli("simulate", str(scenario), "--out", str(out))
    assert r.code == 0, r.err
    assert (tmp_path / "walk.json").is_file()
    return out


def test_emptied_sidecar_is_named_as_overwritten(run_cli, tmp_path):
    csv = _simulated(run_cli, tmp_path)
    (tmp_path / "walk.json").write_text("")
    one_line_error(run_cli("identify", str(csv)), "walk.json: the sidecar is empty (overwritten",
                   "move it away")


def test_sidecar_holding_an_identification_is_named_as_such(run_cli, tmp_path):
    csv = _simulated(run_cli, tmp_path)
    r = run_cli("identify", str(csv), "--json")
    assert r.code == 0, r.err
    assert json.loads(r.out)["bridge_frequencies_hz"]
    (tmp_path / "walk.json").write_text(r.out)
    one_line_error(run_cli("identify", str(csv)), "holds an identification (pedsense identify "
                   "--json), not the simulation's sidecar")
    (tmp_path / "walk.json").unlink()          # moved away, the CSV reads alone
    assert run_cli("identify", str(csv)).code == 0
