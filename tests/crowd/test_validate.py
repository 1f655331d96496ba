"""The crowd validation metric runs, is deterministic, and scores what it claims."""

from __future__ import annotations

import pytest

from pedsense.crowd.validate import crowd_validation, draw_trial
from pedsense.errors import InputError

from .conftest import FAST


def test_draws_are_reproducible_and_in_range():
    b1, s1 = draw_trial(3, 7, 10)
    b2, s2 = draw_trial(3, 7, 10)
    assert b1 == b2 and s1 == s2
    for d in s1:
        p = d["pedestrians"][0]
        assert 45 <= p["mass_kg"] <= 100
        assert 0 <= d["noise"]["level"] <= 0.10
        if p["activity"] == "walking":
            assert 1.6 <= p["pacing_hz"] <= 2.5
    assert len({d["pedestrians"][0].get("pacing_hz") for d in s1}) > 3


def test_crowd_validation_structure_and_scoring():
    r = crowd_validation(5, 2, seed=1, workers=1, identify_options=FAST)
    assert r["crossings"] == 5 and r["trials"] == 2 and len(r["results"]) == 2
    s = r["summary"]
    assert 0.0 <= s["f1_success"] <= 1.0
    for t in r["results"]:
        if t["f1_estimate_hz"] is not None:
            assert t["f1_hit"] == (abs(t["f1_error_pct"]) <= 0.5)
    assert r == crowd_validation(5, 2, seed=1, workers=1, identify_options=FAST)
    with pytest.raises(InputError):
        crowd_validation(0, 1)


def test_hinted_crowds_vote_every_corrected_record():
    """Hinted, each record's modes are moved to the empty bridge, so the consensus uses
    everyone (no walker preference, no one-sided bound) and reaches the 0.5 % window
    (measured: 97-100 % of 100 trials at N = 20, three seeds; docs/crowdsensing.md)."""
    from pedsense.crowd.aggregate import consensus_from_identifications
    from pedsense.crowd.validate import identify_scenarios, run_trial

    _, scen = draw_trial(0, 0, 20)
    idents, truth = identify_scenarios(scen, hinted=True)
    ref = consensus_from_identifications(idents, prefer_walkers=False, fixed_bound=False)
    t = run_trial(0, 0, 20, hinted=True)
    assert t.consensus_hz == ref.frequencies_hz
    r = crowd_validation(20, 8, seed=0, workers=2, hinted=True)
    assert sum(x["f1_hit"] for x in r["results"]) >= 7, [x["f1_error_pct"] for x in r["results"]]
