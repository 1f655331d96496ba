"""Modes found in a record of the walker's own gait carry the gait's p-value, and a blind record
that moves like a walk is read as one.

Real walks from the Oxford step-counter DataSet (Oxford-step-counter/DataSet on GitHub),
CC BY 4.0, over a simulated bridge (``scripts/calibrate_gait_peaks.py`` makes the table from
400 such crossings).
"""

from __future__ import annotations

import numpy as np
import pytest

from pedsense.recordings.io import read_recording
from pedsense.recordings.recording import Recording
from pedsense.signal import identify
from pedsense.signal.gait_noise import GAIT_FALSE_MODE_TABLE, gait_p_value
from pedsense.signal.identify import GAIT_RMS_MPS2
from pedsense.simulate import Scenario
from pedsense.studies.gait_baseline import simulate_with_baseline

BRIDGE = {"length_m": 33.0, "flexural_rigidity_Nm2": 1.389e9, "mass_per_length_kgm": 224.0,
          "elements": 10, "damping_ratio": 0.005}
USER1 = "oxford-step-counter/validation/user1_hand_1506421989895.csv"
SAMSUNG = "oxford-step-counter/optimisation/Samsung_Carmelo_Hard_FrontPocket_1/accelerometer.csv"
PIXEL = "oxford-step-counter/optimisation/Pixel_Jamie_Hard_InHand_1/accelerometer.csv"


def test_the_table_is_a_falling_share_of_crossings():
    s = np.array([r[0] for r in GAIT_FALSE_MODE_TABLE])
    p = np.array([r[1] for r in GAIT_FALSE_MODE_TABLE])
    assert s.size >= 10 and np.all(np.diff(s) > 0)
    assert np.all(np.diff(p) <= 0) and np.all((p > 0) & (p <= 1))
    # a conservative empirical p-value (k + 1) / (n + 1) is never 0: its floor is 1 / (n + 1)
    n = round(1 / p[-1]) - 1
    assert n >= 100
    assert np.allclose(p * (n + 1), np.round(p * (n + 1)), atol=0.02)


def test_gait_p_value_steps_down_the_table():
    table = ((12.0, 0.5), (15.0, 0.2), (20.0, 0.01))
    assert gait_p_value(11.9, table) == 1.0  # below the first row: no statement
    assert gait_p_value(12.0, table) == 0.5
    assert gait_p_value(14.99, table) == 0.5  # the lower row's share: never smaller than measured
    assert gait_p_value(15.0, table) == 0.2
    assert gait_p_value(60.0, table) == 0.01
    assert gait_p_value(float("-inf"), table) == 1.0 and gait_p_value(float("nan"), table) == 1.0


def _crossing(recordings_dir, walk: str, warp: float, ambient_seed: int, mass_kg: float,
              offset_s: float) -> Recording:
    """A crossing of the calibration (``scripts/calibrate_gait_peaks.py``): the real walk
    ``walk`` time-warped by ``warp`` over the simulated bridge at 1 N ambient."""
    import tempfile
    from pathlib import Path

    from pedsense.recordings.pedsense_csv import write_pedsense_csv

    seg = read_recording(recordings_dir / walk).longest_segment()
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "warped.csv"
        write_pedsense_csv(path, (seg.time_s - seg.time_s[0]) / warp,
                           [seg.acceleration_mps2 * warp**2])
        scen = Scenario.from_dict({
            "bridge": BRIDGE, "ambient": {"force_std_N": 1.0, "seed": ambient_seed},
            "simulation": {"sample_rate_hz": 100.0},
            "pedestrians": [{"activity": "walking", "mass_kg": mass_kg, "gait": "normal"}]})
        _, recs, _ = simulate_with_baseline(scen, path, offset_s=offset_s)
    return recs[0]


@pytest.fixture(scope="module")
def pixel_crossing(recordings_dir):
    """Crossing 3 of seed 0: the Pixel's in-hand walk at x1.1877 (cadence about 2.15 Hz)."""
    return _crossing(recordings_dir, PIXEL, 1.1877, 776312778, 86.7, 17.754)


def test_a_blind_record_at_gait_level_is_read_as_a_walk(pixel_crossing):
    """Its comb shows f_p and 2 f_p but not 3 f_p strongly enough for the strict blind test,
    so it used to be read as someone standing: its own pacing line, 2.15 Hz at 22.7 dB, was
    reported as a bridge mode with p = 5e-16."""
    rec = pixel_crossing
    assert float(np.std(rec.acceleration_mps2)) >= GAIT_RMS_MPS2
    ident = identify(rec, use_metadata=False)
    assert ident.pacing_hz == pytest.approx(2.15, abs=0.05)
    assert any("found with a walk's test" in n for n in ident.notes)
    assert any("own gait motion" in n for n in ident.notes)
    assert all(abs(m.frequency_hz / ident.pacing_hz - round(m.frequency_hz / ident.pacing_hz))
               > 0.02 for m in ident.modes), ident.modes
    # the same record declared walking reads the same comb
    walk = identify(rec, use_metadata=False, activity="walking")
    assert walk.pacing_hz == pytest.approx(ident.pacing_hz, rel=1e-9)


def test_the_strict_test_still_decides_a_quiet_blind_record(pixel_crossing):
    """A record below gait level keeps the strict blind comb: the Pixel crossing scaled down
    to a tenth (0.2 m/s^2 RMS) is not read as a walk by the relaxed test."""
    from dataclasses import replace

    quiet = replace(pixel_crossing, acceleration_mps2=0.1 * pixel_crossing.acceleration_mps2)
    assert float(np.std(quiet.acceleration_mps2)) < GAIT_RMS_MPS2
    ident = identify(quiet, use_metadata=False)
    assert not any("found with a walk's test" in n for n in ident.notes)


def test_an_own_gait_records_modes_carry_at_least_the_gait_p_value(recordings_dir):
    """Every mode of a record read as the walker's own gait has p >= the table's share at its
    SNR. Crossing 38 of seed 1 (user1's walk in hand at x1.1544) reports three artefacts, none
    within 30 % of a mode of the bridge (3.59, 14.37, 32.3 Hz): with the white-noise p-value
    alone the strongest, 14.7 dB, read p = 0.0009."""
    rec = _crossing(recordings_dir, USER1, 1.1544, 160744257, 93.64398635171773,
                    116.80297641412517)
    ident = identify(rec, use_metadata=False)
    assert any("own gait motion" in n for n in ident.notes)
    assert ident.modes
    for m in ident.modes:
        snr_db = 20 * np.log10(m.snr)
        assert m.noise_p_value >= gait_p_value(snr_db) >= GAIT_FALSE_MODE_TABLE[-1][1]
        assert m.noise_p_value > 0.01, (m.frequency_hz, snr_db, m.noise_p_value)


def test_a_comb_without_its_second_line_passes_only_when_asked():
    """``find_pacing(lines_without_second=n)``: user1's walk in hand at 1.88 Hz showed lines 1,
    3, 4, 5 and 6 but no 2 f_p, and no test found the comb (its 1 f_p, 32 dB, was reported as a
    bridge mode). With n = 3 f_p and three lines k >= 3 pass; two do not; n = 0 never does."""
    from pedsense.signal.pacing import find_pacing
    from pedsense.signal.types import Peak, Spectrum

    res = 1 / 22.0
    f = np.arange(0, 50.0, res)
    spec = Spectrum(f, np.ones_like(f), res, res, "amplitude", "hann", 100.0, 2200)
    floor = np.ones_like(f)

    def comb(ks):
        return [Peak(k * 1.88, 10 ** (db / 20), 10 ** (db / 20)) for k, db in ks]

    lines = [(1, 32.0), (3, 19.0), (4, 18.0), (5, 17.0), (6, 16.0)]
    kw = dict(band_hz=(1.0, 45.0), min_harmonic_snr_db=6.0, require_third=False)
    assert find_pacing(spec, comb(lines), floor, **kw) is None
    est = find_pacing(spec, comb(lines), floor, lines_without_second=3, **kw)
    assert est is not None and est.pacing_hz == pytest.approx(1.88, abs=1e-3)
    assert 2 not in {k for k, _, _ in est.harmonics}
    assert find_pacing(spec, comb(lines[:3]), floor, lines_without_second=3, **kw) is None
    # a comb with its second line is judged as before
    full = comb([(1, 32.0), (2, 20.0)])
    assert find_pacing(spec, full, floor, **kw) is not None


def test_a_blind_jumper_that_moves_a_lot_keeps_its_bridge_mode():
    """Crowd record 18 of trial 58 of seed 99 (N = 20): two jumps, 1.88 m/s^2 RMS, but its
    motion is the bridge's one line (0.18 m/s^2 beside it). Judged on the plain RMS it was read
    as a walker's own gait (helper-57's review) and f_b1 (2.417 Hz, 45.8 dB) was blanked."""
    from pedsense.crowd.validate import coupled_f1_hz, draw_trial
    from pedsense.signal.gait_noise import GAIT_MOTION_BESIDE_LINE_RMS_MPS2, motion_beside_line_rms
    from pedsense.signal.spectrum import spectrum
    from pedsense.simulate import simulate

    d = draw_trial(99, 58, 20)[1][18]
    assert d["pedestrians"][0]["activity"] == "jumping"
    sim = simulate(Scenario.from_dict(d))
    rec = sim.recording(0)
    assert float(np.std(rec.acceleration_mps2)) > GAIT_RMS_MPS2
    assert motion_beside_line_rms(rec, spectrum(rec)) < GAIT_MOTION_BESIDE_LINE_RMS_MPS2
    ident = identify(rec, use_metadata=False)
    assert not any("own gait" in n for n in ident.notes), ident.notes
    f1 = coupled_f1_hz(sim)
    assert any(abs(m.frequency_hz / f1 - 1) < 0.005 for m in ident.modes), (f1, ident.modes)


def test_a_wider_band_raises_the_gait_p_value_as_for_white_noise():
    table = ((12.0, 0.1),)
    assert gait_p_value(15.0, table, band_hz=(1.0, 45.0)) == pytest.approx(0.1)
    assert gait_p_value(15.0, table, band_hz=(1.0, 23.0)) == pytest.approx(0.1)  # kept
    assert gait_p_value(15.0, table, band_hz=(1.0, 89.0)) == pytest.approx(1 - 0.9**2)


def test_a_record_at_a_gaits_level_without_a_comb_takes_the_gait_p_value(recordings_dir):
    """Crossing 39 of seed 3 (the Samsung's front-pocket walk at x1.1097): no test finds its
    comb, but it moves like a walker; its modes (13.8 and 12.9 dB) kept the white-noise p-values
    0.0026 and 0.017, and no note said why they might be the gait's."""
    from pedsense.signal.gait_noise import GAIT_MOTION_BESIDE_LINE_RMS_MPS2, motion_beside_line_rms
    from pedsense.signal.spectrum import spectrum

    rec = _crossing(recordings_dir, SAMSUNG, 1.1097, 417162118, 62.22282964461505,
                    140.99070567768135)
    assert motion_beside_line_rms(rec, spectrum(rec)) >= GAIT_MOTION_BESIDE_LINE_RMS_MPS2
    ident = identify(rec, use_metadata=False)
    assert ident.pacing_hz is None and ident.modes
    assert any("yet no gait comb was found" in n for n in ident.notes), ident.notes
    for m in ident.modes:
        assert m.noise_p_value >= gait_p_value(20 * np.log10(m.snr), band_hz=ident.band_hz)
        assert m.noise_p_value > 0.05
    white = identify(rec, use_metadata=False, gait_p_values=False)
    assert [m.frequency_hz for m in white.modes] == [m.frequency_hz for m in ident.modes]
    assert min(m.noise_p_value for m in white.modes) < 0.01
