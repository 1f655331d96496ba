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
    assert s["f1_success"] == sum(t["f1_hit"] for t in r["results"]) / 2
    for t in r["results"]:
        if t["f1_estimate_hz"] is not None:
            assert t["f1_hit"] == (abs(t["f1_error_pct"]) <= 0.5)
        shifts = t["coupled_f1_shift_pct"]
        assert len(shifts) == 5
        assert t["f1_reachable"] == (min(abs(x) for x in shifts) <= 0.5)
    assert s["f1_reachable"] == sum(t["f1_reachable"] for t in r["results"]) / 2
    assert r == crowd_validation(5, 2, seed=1, workers=1, identify_options=FAST)
    with pytest.raises(InputError, match="crossings must be at least 1, got 0"):
        crowd_validation(0, 1)
    # the library names its own parameters, not the command line's options
    with pytest.raises(InputError, match="^trials must be at least 1, got 0$"):
        crowd_validation(5, 0)
    with pytest.raises(InputError, match="^seed must be a non-negative integer, got -1$"):
        crowd_validation(5, 1, seed=-1)


def test_hinted_crowds_vote_every_corrected_record():
    """Hinted, each record's modes are moved to the empty bridge, so the consensus uses
    everyone symmetrically (trimmed mean, no walker preference) and reaches the 0.5 % window
    (measured: 98 / 99 % of 100 trials at N = 20, seeds 0 / 4242; docs/crowdsensing.md §2)."""
    from pedsense.crowd.aggregate import consensus_from_identifications
    from pedsense.crowd.validate import identify_scenarios, run_trial

    _, scen = draw_trial(0, 0, 20)
    idents, truth = identify_scenarios(scen, hinted=True)
    ref = consensus_from_identifications(idents, prefer_walkers=False, estimator="trimmed-mean")
    t = run_trial(0, 0, 20, hinted=True)
    assert t.consensus_hz == ref.frequencies_hz
    r = crowd_validation(20, 8, seed=0, workers=2, hinted=True)
    assert sum(x["f1_hit"] for x in r["results"]) >= 7, [x["f1_error_pct"] for x in r["results"]]


def test_a_known_bridge_mass_reaches_the_consensus_of_blind_records():
    """``known_bridge_mass``: the same blind records, the consensus told m_b L / 2."""
    from pedsense.crowd.aggregate import consensus_from_identifications
    from pedsense.crowd.validate import identify_scenarios, run_trial

    bridge, scen = draw_trial(2, 1, 5)
    idents, _ = identify_scenarios(scen, identify_options=FAST)
    mm = 0.5 * bridge["mass_per_length_kgm"] * bridge["length_m"]
    ref = consensus_from_identifications(idents, modal_mass_kg=mm)
    blind = consensus_from_identifications(idents)
    t = run_trial(2, 1, 5, identify_options=FAST, known_bridge_mass=True)
    assert t.consensus_hz == ref.frequencies_hz
    assert ref.frequencies_hz != blind.frequencies_hz  # the mass moved the refinement
    with pytest.raises(InputError, match="exclude each other"):
        run_trial(2, 1, 5, hinted=True, known_bridge_mass=True)
    with pytest.raises(InputError, match="exclude each other"):
        crowd_validation(5, 1, hinted=True, known_bridge_mass=True)


def test_reachable_is_judged_on_the_pedestrians_coupled_frequencies():
    from pedsense.crowd.validate import TrialResult

    def trial(coupled):
        return TrialResult(trial=0, f1_hz=4.0, f2_hz=16.0, consensus_hz=(4.0,), f1_estimate_hz=4.0,
                           f2_estimate_hz=None, f1_support=3, f2_considered=True,
                           tolerance_pct=0.5, activities={"standing": 2}, coupled_f1_hz=coupled)

    assert trial((3.96, 3.99)).f1_reachable is True  # -0.25 % is inside the window
    assert trial((3.96, 3.97)).f1_reachable is False  # -1 % and -0.75 %: every record is low
    assert trial(()).f1_reachable is None


def test_f_b1_is_the_lowest_consensus_mode_not_the_nearest():
    """A spurious consensus mode 2.5 % below f_b1 is what a blind reader takes for f_b1: the
    trial is found (within 3 %) but missed; the looser 'nearest' reading would count it."""
    from pedsense.crowd.validate import TrialResult, summarize

    t = TrialResult(trial=0, f1_hz=4.0, f2_hz=16.0, consensus_hz=(3.9, 4.004, 16.0),
                    f1_estimate_hz=3.9, f2_estimate_hz=16.0, f1_support=5, f2_considered=True,
                    tolerance_pct=0.5, activities={"walking": 5}, f1_nearest_hz=4.004)
    assert not t.f1_hit and t.f1_found and t.f1_nearest_hit
    far = TrialResult(trial=1, f1_hz=4.0, f2_hz=16.0, consensus_hz=(2.0, 4.0), f1_estimate_hz=2.0,
                      f2_estimate_hz=None, f1_support=5, f2_considered=True, tolerance_pct=0.5,
                      activities={"walking": 5}, f1_nearest_hz=4.0)
    assert not far.f1_found and not far.f1_hit and far.f1_nearest_hit
    s = summarize([t, far])
    assert s["f1_success"] == 0.0 and s["f1_found"] == 0.5 and s["f1_nearest_success"] == 1.0


def test_a_fixed_pedestrian_lowers_f_b1_and_a_walker_barely_does():
    """Below 9 Hz a standing body's dynamic mass is positive (paper Eq. 1), so the coupled f_b1
    lies below the empty bridge's; the light walking body (Eq. 3) moving through the mode
    shape shifts it far less (docs/crowdsensing.md: median -0.1 %)."""
    from pedsense.crowd.validate import coupled_f1_hz
    from pedsense.simulate import Scenario, simulate

    bridge, scen = draw_trial(0, 0, 20)
    shifts: dict[str, list[float]] = {"walking": [], "fixed": []}
    for d in scen[:8]:
        d = {**d, "simulation": {**d["simulation"], "duration_s": 2.0}}
        sim = simulate(Scenario.from_dict(d))
        f1 = sim.truth["bridge_frequencies_hz"][0]
        kind = "walking" if d["pedestrians"][0]["activity"] == "walking" else "fixed"
        shifts[kind].append(coupled_f1_hz(sim) / f1 - 1.0)
    assert shifts["walking"] and shifts["fixed"]
    assert all(s < 0 for s in shifts["fixed"])
    assert max(abs(s) for s in shifts["walking"]) < min(abs(s) for s in shifts["fixed"])


def test_the_oracle_removes_each_records_own_shift_and_averages_by_uncertainty():
    """The oracle keeps each record's error against its own coupled f_b1 (picking, of its
    modes within 3 % of that coupled value, the nearest) and weights by 1/(u^2 + 0.2 %^2), a
    missing uncertainty counting as the 0.2 % floor."""
    from pedsense.crowd.validate import oracle_f1_error_pct
    from pedsense.signal import Identification
    from pedsense.signal.types import BridgeMode

    def ident(*modes):
        return Identification(bridge_frequencies_hz=tuple(f for f, _ in modes), pacing_hz=None,
                              resolution_hz=0.04, peaks=(),
                              modes=tuple(BridgeMode(f, u, 10.0, "peak") for f, u in modes))

    # record A: coupled 3.96 (1 % low), read 3.964 (+0.1 % against it), u 0.1 %;
    # record B: coupled 4.0, read 3.98 (-0.5 %), no uncertainty; a wrong peak 4.08 is skipped;
    # record C: nothing near its coupled f_b1; record D: coupled 3.84 (4 % low, a heavy person
    # on a light span), read 3.85: outside a window around f_b1, inside its own
    idents = [ident((3.964, 0.001 * 3.964)), ident((3.98, float("nan")), (4.08, 0.001)),
              ident((8.0, 0.01)), ident((3.85, 0.002 * 3.85))]
    got = oracle_f1_error_pct(idents, [3.96, 4.0, 3.99, 3.84])
    wa, wb, wd = 1 / (0.001**2 + 0.002**2), 1 / (2 * 0.002**2), 1 / (2 * 0.002**2)
    want = 100 * (wa * (3.964 / 3.96 - 1) + wb * (3.98 / 4.0 - 1) + wd * (3.85 / 3.84 - 1)) / (
        wa + wb + wd)
    assert got == pytest.approx(want, rel=1e-9)
    assert oracle_f1_error_pct(idents[2:3], [3.99]) is None
    # blind trials carry it (on real identifications, it finds f_b1), hinted ones do not
    r = crowd_validation(5, 2, seed=1, workers=1, identify_options=FAST)
    assert all(t["oracle_f1_error_pct"] is not None for t in r["results"])
    assert r["summary"]["f1_oracle_success"] is not None
    h = crowd_validation(5, 1, seed=1, workers=1, identify_options=FAST, hinted=True)
    assert h["results"][0]["oracle_f1_error_pct"] is None
    assert h["summary"]["f1_oracle_success"] is None
