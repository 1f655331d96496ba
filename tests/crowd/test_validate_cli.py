"""``pedsense validate --crowd`` wiring (the metric itself is tested in test_validate.py)."""

import json


def test_validate_crowd_json(run_cli):
    r = run_cli("validate", "--crowd", "--crossings", "3", "--cases", "2", "--seed", "5",
                "--workers", "1", "--json")
    assert r.code == 0, r.err
    out = json.loads(r.out)
    assert out["crossings"] == 3 and out["trials"] == 2
    assert len(out["results"]) == 2
    assert out["summary"]["f1_success"] == sum(t["f1_hit"] for t in out["results"]) / 2


def test_validate_crowd_bad_crossings(run_cli):
    r = run_cli("validate", "--crowd", "--crossings", "0", "--cases", "1")
    assert r.code == 2 and "--crossings must be between 1 and 1,000, got 0" in r.err, r.err


def test_validate_crowd_known_bridge_mass(run_cli):
    r = run_cli("validate", "--crowd", "--crossings", "3", "--cases", "1", "--seed", "5",
                "--workers", "1", "--json", "--known-bridge-mass")
    assert r.code == 0, r.err
    assert json.loads(r.out)["known_bridge_mass"] is True
    r = run_cli("validate", "--cases", "1", "--known-bridge-mass")
    assert r.code == 2 and "--known-bridge-mass applies to the crowd metric" in r.err
    r = run_cli("validate", "--crowd", "--cases", "1", "--hinted", "--known-bridge-mass")
    assert r.code == 2 and "exclude each other" in r.err
