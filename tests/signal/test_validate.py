"""pedsense validate: deterministic case draws, summary structure, CLI."""

import json

import numpy as np
import pytest

from pedsense.signal.validate import draw_case, run_case, validate


def test_case_draws_are_deterministic_and_in_range():
    import numpy as np

    for c in range(30):
        d = draw_case(11, c)
        assert d == draw_case(11, c)
        b = d["bridge"]
        f1 = np.pi / (2 * b["length_m"] ** 2) * np.sqrt(b["flexural_rigidity_Nm2"] / b["mass_per_length_kgm"])
        assert 1.5 <= f1 <= 8.0 and 15 <= b["length_m"] <= 50 and 0 <= b["damping_ratio"] <= 0.02
        p = d["pedestrians"][0]
        assert 45 <= p["mass_kg"] <= 100 and 0 <= d["noise"]["level"] <= 0.1
        if "position_m" in p:
            u = p["position_m"] / b["length_m"]
            assert 0.15 <= u <= 0.85 and abs(u - 0.5) >= 0.08


def test_run_case_and_summary():
    results, summary = validate(3, 3, workers=1)
    assert [x.case for x in results] == list(range(3))
    assert run_case(3, 1) == results[1]  # same draw, same answer
    assert set(summary) == {"standing", "jumping", "walking", "all"}
    # each rate is the share of its cases that succeeded (three cases: one per activity)
    for name, s in summary.items():
        mine = [x for x in results if name in ("all", x.activity)]
        assert s["blind_f1_success"] == pytest.approx(np.mean([x.blind_success for x in mine]))
        assert s["hinted_f1_success"] == pytest.approx(np.mean([x.hinted_success for x in mine]))
    json.dumps([x.to_dict() for x in results], allow_nan=False)
    # the bridge-mass-only identification runs for the fixed pedestrians, not the walker
    assert [x.bridge_mass_f1_hz is None for x in results] == [False, False, True]
    assert summary["walking"]["bridge_mass_f1_success"] is None
    assert summary["all"]["bridge_mass_cases"] == 2
    for x in results[:2]:
        assert x.bridge_mass_f1_hz > x.blind_f1_hz  # corrected upwards, for the person's mass
        assert x.bridge_mass_success == (abs(x.bridge_mass_f1_hz / x.true_f1_hz - 1) <= 0.01)


def test_cli_validate_json(run_cli):
    r = run_cli("validate", "--cases", "3", "--seed", "1", "--workers", "1", "--json")
    assert r.code == 0, r.err
    d = json.loads(r.out)
    assert d["cases"] == 3 and len(d["results"]) == 3 and "all" in d["summary"]
    # the command prints what the library computes for the same seed
    results, summary = validate(3, 1, workers=1)
    assert d["results"] == json.loads(json.dumps([x.to_dict() for x in results]))
    assert d["summary"] == json.loads(json.dumps(summary))


def test_cli_validate_table_fits_80_columns(run_cli, monkeypatch):
    monkeypatch.setenv("COLUMNS", "80")
    r = run_cli("validate", "--cases", "4", "--seed", "1", "--workers", "1")
    assert r.code == 0, r.err
    lines = r.out.splitlines()
    assert max(len(x) for x in lines) <= 80
    assert "…" not in r.out  # nothing cut off, headers included
    # one row per activity (4 cases: every activity), no cell folded onto a second line
    rows = [x for x in lines if x.startswith("│")]
    assert [x.split("│")[1].strip() for x in rows] == ["standing", "jumping", "walking", "all"]
    assert "rates and errors in %" in r.out
    assert "bridge mass known" in r.out
    # the ceiling is a mean probability (CaseResult.ceiling), not a share of cases: 92.1 % of
    # 150 walking cases had read as 138.15 cases
    legend = " ".join(r.out.split())
    assert "ceiling = expected success rate" in legend and "not a count of cases" in legend
    assert "the share whose" not in legend


def test_cli_validate_bad_cases(run_cli):
    r = run_cli("validate", "--cases", "0")
    assert r.code == 2 and r.err.strip().count("\n") == 0
    assert "--cases must be between 1 and 100,000, got 0" in r.err, r.err


def test_library_errors_name_its_parameters():
    from pedsense.errors import InputError

    with pytest.raises(InputError, match="^cases must be at least 1, got 0$"):
        validate(0, 1)
    with pytest.raises(InputError, match="^seed must be a non-negative integer, got -2$"):
        validate(1, -2)


def test_ceiling_is_the_variance_floor_probability_with_and_without_the_mass_shift():
    from scipy.stats import norm

    from pedsense.signal.validate import CaseResult

    def case(coupled, xi, duration=20.0, true=4.0):
        return CaseResult(case=0, activity="standing", params={}, true_f1_hz=true, true_f2_hz=16.0,
                          coupled_f1_hz=coupled, blind_f1_hz=None, hinted_f1_hz=None,
                          f2_considered=False, f2_hit=False, blind_pacing_hz=None,
                          coupled_damping_ratio=xi, duration_s=duration)

    # sigma/f = sqrt(xi / (2 pi f T)) chosen as 0.5 %: P(|e| <= 1 %) = 2 Phi(2) - 1
    xi = 0.005**2 * 2 * np.pi * 4.0 * 20.0
    assert case(4.0, xi).ceiling(hinted=False) == pytest.approx(2 * norm.cdf(2.0) - 1, rel=1e-9)
    # a 2 % mass shift: blind success is out of reach, hinted it is corrected
    shifted = case(3.92, 1e-6)
    assert shifted.ceiling(hinted=False) < 1e-6
    assert shifted.ceiling(hinted=True) > 0.999
    # no damping ratio known: the mass shift alone decides
    walker = case(3.99, None)
    assert walker.ceiling(hinted=False) == 1.0 and case(3.9, None).ceiling(hinted=False) == 0.0
    assert case(None, 0.01).ceiling(hinted=True) is None


def test_summary_reports_ceilings():
    results, summary = validate(3, 3, workers=1)
    for name in ("standing", "jumping"):
        s = summary[name]
        assert 0.0 <= s["blind_f1_ceiling"] <= s["hinted_f1_ceiling"] + 1e-12 <= 1.0 + 1e-12
