"""Identification on the simulator's records of the paper's scenarios (§3), judged over many seeds."""

import numpy as np
import pytest

import pedsense.simulate as simulate_mod
from pedsense.signal import identify


def _scenario(activity, seed, noise=0.0):
    ped = {"activity": activity, "mass_kg": 60.0}
    if activity == "walking":
        ped["gait"] = "normal"
    else:
        ped["position_m"] = 9.9
    d = {"bridge": {"length_m": 33.0, "flexural_rigidity_Nm2": 1.389e9, "mass_per_length_kgm": 224.0,
                    "elements": 10, "damping_ratio": 0.0},
         "ambient": {"force_std_N": 1.0, "seed": seed},
         "simulation": {"duration_s": 22.0, "sample_rate_hz": 100.0, "solver": "coupled"},
         "pedestrians": [ped], "noise": {"level": noise, "seed": seed + 1000}}
    return simulate_mod.simulate(simulate_mod.Scenario.from_dict(d))


def _f1_errors(activity, seeds, against="coupled"):
    errs = []
    for seed in seeds:
        sim = _scenario(activity, seed)
        ref = (sim.truth["coupled_frequencies_hz"] if against == "coupled"
               else sim.truth["bridge_frequencies_hz"])[0]
        fb = identify(sim.recording(0), use_metadata=False).bridge_frequencies_hz
        errs.append(abs(fb[0] - ref) / ref * 100 if fb else np.inf)
    return np.array(errs)


def test_jumping_f1_within_0p3_percent_of_coupled_every_seed():
    # measured over 40 seeds: median 0.003 %, max 0.007 %
    assert np.all(_f1_errors("jumping", range(10)) <= 0.3)


def test_standing_f1_median_error_against_coupled():
    # measured over 40 seeds (2026-12-15): median 0.14 %, 95th pct 0.82 %, max 1.3 % (random
    # response of a 0.16 %-damped mode; variance floor 0.18 %)
    errs = _f1_errors("standing", range(12))
    assert np.median(errs) <= 0.5
    assert np.mean(errs <= 1.0) >= 0.8


def test_walking_pacing_and_f1_blind():
    paces, errs = [], []
    for seed in range(8):
        sim = _scenario("walking", seed)
        ident = identify(sim.recording(0), use_metadata=False)
        paces.append(ident.pacing_hz)
        ref = sim.truth["bridge_frequencies_hz"][0]
        fb = ident.bridge_frequencies_hz
        errs.append(abs(fb[0] - ref) / ref * 100 if fb else np.inf)
    assert all(p is not None and abs(p - 2.0) < 0.02 for p in paces)
    # measured over 40 seeds (2026-12-15): median 0.42 %, max 1.0 % against the empty bridge
    assert np.median(errs) <= 1.0


def test_standing_second_and_third_modes_found():
    # mode 2 is a ~1.3-bin-wide random-response cluster (coupled damping 0.41 %); over seeds 0-5
    # its fitted frequency scatters by up to 0.55 % (rectangular-window fit; Hann: 0.46 %)
    for seed in range(3):
        sim = _scenario("standing", seed)
        fb = np.array(identify(sim.recording(0), use_metadata=False).bridge_frequencies_hz)
        for ref in sim.truth["coupled_frequencies_hz"][1:3]:
            assert np.min(np.abs(fb - ref)) / ref < 0.01


def test_hinted_standing_reports_empty_bridge_estimate_closer_to_truth():
    sim = _scenario("standing", 0)
    rec = sim.recording(0)
    ident = identify(rec, bridge_mass_per_length_kgm=224.0)
    assert ident.empty_bridge_frequencies_hz is not None
    true_empty = sim.truth["bridge_frequencies_hz"][0]
    coupled = sim.truth["coupled_frequencies_hz"][0]
    shift = ident.empty_bridge_frequencies_hz[0] / ident.bridge_frequencies_hz[0]
    assert shift == pytest.approx(true_empty / coupled, rel=1e-3)


@pytest.mark.parametrize("case", [31, 37, 144])
def test_ripples_of_the_body_mode_below_f1_are_not_reported(case):
    """Validation draws (seed 2026) where a pedestrian's own heavily damped coupled mode left
    a weak (~13 dB) ripple 27-79 % below f_b1 that was reported as the lowest bridge mode
    (two jumpers, one person standing)."""
    from pedsense.signal.validate import draw_case
    from pedsense.simulate import Scenario, simulate

    sim = simulate(Scenario.from_dict(draw_case(2026, case)))
    ident = identify(sim.recording(0), use_metadata=False)
    fc = sim.truth["coupled_frequencies_hz"][0]
    assert ident.bridge_frequencies_hz[0] == pytest.approx(fc, rel=0.01)
    assert any("ripples of the pedestrian" in n for n in ident.notes)
    lows = [p for p in ident.peaks if p.frequency_hz < 0.8 * fc and p.snr_db > 12.0]
    assert lows and all(p.label == "unknown" for p in lows)


def test_a_standing_record_with_someone_else_walking_keeps_their_comb_out():
    """examples/two-pedestrians.toml: a person standing at 9.9 m while another walks across.
    Told "standing", identification used to skip the comb search and reported the walker's
    harmonics (2.0, 4.0, 6.0 Hz) as bridge frequencies."""
    from pathlib import Path

    from pedsense.simulate import Scenario, simulate

    toml = Path(__file__).resolve().parents[2] / "examples" / "two-pedestrians.toml"
    sim = simulate(Scenario.from_toml(toml))
    rec = sim.recording(0)
    ident = identify(rec, activity="standing", use_metadata=False)
    fp = ident.pacing_hz
    assert fp == pytest.approx(2.0, abs=0.01)
    for f in ident.bridge_frequencies_hz:
        k = round(f / fp)
        assert abs(f - k * fp) > 0.1, ident.bridge_frequencies_hz
    assert any("someone else walking" in n for n in ident.notes)
    # the mode fit leaves the comb's bins out: f_b1 was 3.650 Hz (+2.3 %), pulled up by the
    # 4 Hz line's skirt; with the walker anywhere on the span the coupled f_b1 is 3.557-3.568
    fc = sim.truth["coupled_frequencies_hz"][0]
    assert ident.bridge_frequencies_hz[0] == pytest.approx(fc, rel=0.01)


def test_a_sensor_on_the_deck_reads_the_empty_bridge():
    """No body on the sensor (``activity="deck"``): a point of the deck under ambient
    excitation alone holds the FE frequencies themselves, and the empty-bridge estimate is
    the identified value (nothing to correct)."""
    from pedsense.recordings.recording import Recording

    errs = []
    for seed in range(1, 11):
        d = _scenario("standing", seed).scenario.to_dict()
        d["pedestrians"] = []
        d["simulation"]["stations_m"] = [9.9]
        sim = simulate_mod.simulate(simulate_mod.Scenario.from_dict(d))
        acc = sim.bridge_acceleration_mps2[0]
        rng = np.random.default_rng(seed)
        acc = acc + 0.02 * acc.std() * rng.standard_normal(acc.size)
        ident = identify(Recording(sim.time_s, acc, sim.sample_rate_hz), activity="deck")
        f1 = sim.truth["bridge_frequencies_hz"][0]
        errs.append(ident.bridge_frequencies_hz[0] / f1 - 1.0)
        assert ident.empty_bridge_frequencies_hz == ident.bridge_frequencies_hz
        assert not any(p.label in ("pedestrian", "hump") for p in ident.peaks)
        assert any("adds no body mass" in n for n in ident.notes)
    # a random response over 22 s scatters by a few tenths of a percent (one bin is 1.6 %),
    # without bias (measured: median +0.02 %, median |error| 0.29 %; a 60 kg person standing
    # at the same point reads -0.69 %)
    assert abs(np.median(errs)) < 0.002, errs
    assert np.median(np.abs(errs)) < 0.005 and max(abs(e) for e in errs) < 0.01, errs
