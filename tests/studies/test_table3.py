"""Table 3: the paper's method against the paper's numbers, pedsense's estimator against truth."""

from __future__ import annotations

import json

import numpy as np
import pytest

from pedsense.simulate import simulate
from pedsense.studies import paper
from pedsense.studies.methods import (
    hann_spectrum,
    match,
    newmark_apparent_hz,
    paper_bin,
    paper_hump_midpoint,
    paper_method,
)
from pedsense.studies.table3 import (
    WALKING_DURATION_S,
    run_scenario,
    table3_scenario,
    within_one_bin,
)

SEEDS = range(7)


def _paper_method_run(activity: str, seed: int) -> tuple[list[float | None], float]:
    sc = table3_scenario(activity, seed)
    sim = simulate(sc)
    guide = newmark_apparent_hz(sim.truth["bridge_frequencies_hz"][:3], sim.solver_info["time_step_s"])
    kw = {"walking_speed_mps": 1.5, "span_m": 33.0} if activity == "walking" else {}
    rec = sim.recording(0)
    return paper_method(rec, list(guide), **kw), rec.sample_rate_hz / rec.n_samples


# ------------------------------------------------------------------ the paper's numbers
def test_the_quoted_paper_numbers_are_the_papers():
    """The studies and the tests below judge against ``studies.paper``: its numbers are held
    here to the paper's own text (Table 3, section 4.4 and 4.2, written out from the paper
    and GUIDE.md section 4), so a typo there cannot move what the tests compare with."""
    assert paper.TABLE3_HZ == {"standing": (3.545, 14.318, 32.227),
                               "jumping": (3.545, 14.318, 32.227),
                               "walking": (3.544, 14.357, 32.235)}
    assert paper.TABLE3_ERROR_PCT == {"standing": (1.34, 0.38, 0.39),
                                      "jumping": (1.34, 0.38, 0.39),
                                      "walking": (1.36, 0.11, 0.36)}
    # the printed errors are |true - identified| / true of the paper's true values, rounded
    true = (3.593, 14.373, 32.353)
    for act, found in paper.TABLE3_HZ.items():
        for t, f, e in zip(true, found, paper.TABLE3_ERROR_PCT[act], strict=True):
            assert round(100 * (t - f) / t, 2) == e, (act, t, f, e)
    # the standing/jumping values are FFT bins of 1/22 Hz: 78/22, 315/22, 709/22 (GUIDE section 4)
    assert [round(f * 22) for f in paper.TABLE3_HZ["standing"]] == [78, 315, 709]
    assert {k: (c["ei"], c["activity"], c["paper_hz"]) for k, c in paper.STIFFNESS_CASES.items()} == {
        1: (3.548e9, "standing", (5.741, 22.965, 51.693)),
        2: (3.548e9, "jumping", (5.741, 22.965, 51.693)),
        3: (8.711e8, "walking", (2.845, 11.379, 25.614)),
        4: (4.307e8, "walking", (2.000, 8.001, 18.010))}
    assert paper.JOG_IDENTIFIED_FB1_HZ == 3.4965
    assert (paper.BRIDGE["length_m"], paper.BRIDGE["flexural_rigidity_Nm2"],
            paper.BRIDGE["mass_per_length_kgm"], paper.BRIDGE["elements"]) == (33.0, 1.389e9, 224.0, 10)
    assert (paper.PEDESTRIAN_MASS_KG, paper.POSITION_M, paper.SAMPLE_RATE_HZ, paper.DURATION_S) == (
        60.0, 9.9, 100.0, 22.0)
    assert paper.STANDING_PEDESTRIAN_HZ == 5.741


# ------------------------------------------------------------------ the method itself
def test_paper_bin_picks_the_fft_bin_of_a_tone():
    fs, n = 100.0, 2200
    t = np.arange(n) / fs
    f0 = 3.57  # between bins 78 and 79 of 1/22 Hz, nearer 78.5
    x = np.sin(2 * np.pi * f0 * t) + 0.3 * np.sin(2 * np.pi * 4.0 * t)
    got = paper_bin(hann_spectrum(x, fs), 3.59)
    assert got is not None
    assert abs(got - f0) <= 0.5 / 22 + 1e-9  # the nearest bin
    assert abs(got * 22 - round(got * 22)) < 1e-9  # and it is a bin


def test_hump_midpoint_of_two_tones():
    fs, n = 100.0, 2200
    t = np.arange(n) / fs
    x = np.sin(2 * np.pi * (14.0 - 3 / 22) * t) + np.sin(2 * np.pi * (14.0 + 3 / 22) * t)
    mid = paper_hump_midpoint(hann_spectrum(x, fs), 14.0, 3 / 22)
    assert mid == pytest.approx(14.0, abs=1e-9)


def test_newmark_period_elongation_matches_guide():
    # GUIDE §5: at 1 ms the error at 32 Hz is -0.34 %; at 10 ms a 32 Hz mode appears at 25.08 Hz
    assert newmark_apparent_hz(32.0, 1e-3) / 32.0 - 1 == pytest.approx(-0.0034, abs=2e-4)
    assert float(newmark_apparent_hz(32.0, 1e-2)) == pytest.approx(25.08, abs=0.01)


def test_within_one_bin_is_strict_beyond_a_bin():
    assert within_one_bin([3.5909], (3.545,), 1 / 22)[0]
    assert not within_one_bin([3.6364], (3.545,), 1 / 22)[0]
    assert within_one_bin([None], (3.545,), 1 / 22) == [False]


def test_match_names_modes_only_near_truth():
    assert match([3.56, 10.4, 14.35], [3.59, 14.37, 32.34]) == [3.56, 14.35, None]


# ------------------------------------------------------------------ against the paper
@pytest.mark.parametrize("activity", ["standing", "jumping", "walking"])
def test_paper_method_reproduces_table3_within_one_bin(activity):
    """Over several ambient seeds the paper's FFT-bin value sits within one bin of Table 3."""
    runs = [_paper_method_run(activity, s) for s in SEEDS]
    est = np.array([[np.nan if v is None else v for v in r[0]] for r in runs])
    df = runs[0][1]
    assert df == pytest.approx(1 / (WALKING_DURATION_S if activity == "walking" else 22.0))
    median = list(np.median(est, axis=0))
    assert all(within_one_bin(median, paper.TABLE3_HZ[activity], df)), (median, paper.TABLE3_HZ[activity])
    per_seed = np.array([within_one_bin(list(r[0]), paper.TABLE3_HZ[activity], df) for r in runs])
    assert per_seed.mean(axis=0).min() >= 0.5, per_seed.mean(axis=0)


def test_paper_method_errors_have_the_papers_size():
    """Table 3's errors are within 2 %; the FFT-bin method cannot do better than ~Δf/2."""
    for activity in ("standing", "walking"):
        est, df = _paper_method_run(activity, 0)
        true = simulate(table3_scenario(activity, 0)).truth["bridge_frequencies_hz"][:3]
        for e, t in zip(est, true, strict=True):
            assert e is not None and abs(e - t) / t < 0.02


# ------------------------------------------------------------------ pedsense's estimator
def test_pedsense_fb1_jumping_within_0p3pct_of_coupled_over_seeds():
    errs = []
    for s in range(5):
        r = run_scenario("jumping", s)
        assert r.pedsense_hz[0] is not None
        errs.append(abs(r.pedsense_hz[0] - r.coupled_hz[0]) / r.coupled_hz[0])
    assert max(errs) <= 0.003, errs


def test_pedsense_fb1_standing_against_coupled_over_seeds():
    """The issue's target is f_b1 within 0.3 % of the coupled frequency. One 22 s ambient record
    scatters f_b1 by several tenths of a percent (GUIDE §4), so it is met in only part of the
    realisations: this guards what is reached (measured 2026-12-15 over 40 seeds: 75 % within
    0.3 %, median 0.14 %); the shortfall is reported in docs/reproduction.md."""
    r = [run_scenario("standing", s) for s in range(10)]
    errs = np.array([abs(x.pedsense_hz[0] - x.coupled_hz[0]) / x.coupled_hz[0]
                     if x.pedsense_hz[0] is not None else np.inf for x in r])
    # these 10 seeds: median 0.19 %, 70 % within 0.3 %
    assert np.median(errs) <= 0.003
    assert np.mean(errs <= 0.003) >= 0.5


def test_pedsense_beats_half_a_bin_on_standing_median():
    """Sub-bin estimation: the median |f_b1 error| over seeds is below half an FFT bin (0.64 %)."""
    errs = []
    for s in range(5):
        r = run_scenario("standing", s)
        assert r.pedsense_hz[0] is not None
        errs.append(abs(r.pedsense_hz[0] - r.coupled_hz[0]) / r.coupled_hz[0])
    assert float(np.median(errs)) < 0.5 / 22 / 3.568


def test_coupled_truth_is_below_empty_bridge():
    r = run_scenario("standing", 0)
    assert r.coupled_hz[0] == pytest.approx(3.568, abs=2e-3)  # GUIDE §4
    assert r.true_hz[0] == pytest.approx(3.5919, abs=1e-3)


def test_table3_study_writes_files_and_seed_statistics(tmp_path):
    from pedsense.studies.registry import run_study

    r = run_study("table3", tmp_path, seed=0, n_seeds=2)
    names = {p.name for p in r.files}
    assert {"table3.csv", "table3.png", "table3.json"} <= names
    data = json.loads((tmp_path / "table3.json").read_text())
    over = data["findings"]["over_seeds"]
    assert [s["name"] for s in over] == ["standing", "jumping", "walking"]
    assert all(s["seeds"] == [0, 1] for s in over)
    # seed 0 of the statistics is the table itself
    t = {s["name"]: s for s in data["findings"]["scenarios"]}
    for s in over:
        lo, hi = s["paper_method_hz"][1]["min"], s["paper_method_hz"][1]["max"]
        assert lo <= t[s["name"]]["paper_method_hz"][1] <= hi
