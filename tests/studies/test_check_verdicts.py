"""Checks of the reproduction that once could not fail, fed data for which they must fail and
data for which they must hold (review: the fig15 "coarser resolution" check was the record
length, set by the crossing time; the fig16 correlation was Eq. (10)'s noise level, the same
for any signal).

Small synthetic inputs, no simulation.
"""

from __future__ import annotations

import numpy as np
import pytest

from pedsense.model.excitation import add_measurement_noise
from pedsense.studies import paper
from pedsense.studies.methods import hann_spectrum, paper_bin
from pedsense.studies.parametric import (
    _jog_measured,
    accuracy_with_speed,
    eq10_check,
    eq10_noise_ratios,
)

FS = 100.0


def _signal(n: int = 2200) -> np.ndarray:
    t = np.arange(n) / FS
    return np.sin(2 * np.pi * 3.6 * t) * np.exp(-0.05 * t) + 0.3 * np.sin(2 * np.pi * 14.3 * t)


# ------------------------------------------------------------------ fig16: Eq. (10)
def test_eq10_holds_for_the_models_noise():
    s = _signal()
    rng = np.random.default_rng(1)
    series = {"a": {lv: (add_measurement_noise(s, lv, rng), s) for lv in (0.0, 0.02, 0.2)}}
    ratios = eq10_noise_ratios(series)
    assert set(ratios["a"]) == {"0.02", "0.2"}  # no ratio for the noise-free level
    assert eq10_check(ratios)


@pytest.mark.parametrize("wrong", ["peak", "variance", "none"])
def test_eq10_fails_for_noise_of_another_size(wrong):
    """Noise scaled by the peak (a sine's is √2 σ), by the variance, or missing."""
    s = _signal()
    n = np.random.default_rng(2).standard_normal(s.size)
    scale = {"peak": np.abs(s).max(), "variance": np.var(s), "none": 0.0}[wrong]
    series = {"a": {lv: (s + lv * scale * n, s) for lv in (0.02, 0.2)}}
    assert not eq10_check(eq10_noise_ratios(series))


def test_eq10_fails_when_one_record_is_off():
    s = _signal()
    rng = np.random.default_rng(3)
    good = {lv: (add_measurement_noise(s, lv, rng), s) for lv in (0.02, 0.2)}
    bad = {0.02: good[0.02], 0.2: (s + 0.2 * 1.2 * np.std(s) * rng.standard_normal(s.size), s)}
    assert eq10_check(eq10_noise_ratios({"a": good}))
    assert not eq10_check(eq10_noise_ratios({"a": good, "b": bad}))


# ------------------------------------------------------------------ fig15: accuracy with speed
def _gait(f_hz: float, duration_s: float) -> dict:
    """A mode at ``f_hz`` recorded for ``duration_s`` s, identified by the paper method."""
    t = np.arange(int(round(duration_s * FS))) / FS
    x = np.sin(2 * np.pi * f_hz * t) + 1e-3 * np.random.default_rng(0).standard_normal(t.size)
    spec = hann_spectrum(x, FS)
    return {"paper_method_fb1_hz": paper_bin(spec, f_hz), "true_fb1_hz": f_hz,
            "resolution_hz": spec.resolution_hz}


def test_accuracy_drops_when_the_fast_record_puts_the_mode_between_bins():
    # 3.55 Hz is bin 71 of a 20 s record and halfway between bins 35 and 36 of a 10 s one
    ok, measured, _ = accuracy_with_speed([_gait(3.55, 20.0), _gait(3.55, 10.0)])
    assert ok, measured
    assert "Δf = 0.05, 0.1 Hz" in measured


def test_accuracy_does_not_drop_when_the_mode_sits_on_the_fast_records_bin():
    # 3.6 Hz is a bin of both records: the paper method is exact at either speed, as pedsense's
    # jog (3.592 Hz, 0.005 Hz from a bin of 10.01 s) nearly is
    ok, measured, why = accuracy_with_speed([_gait(3.6, 20.0), _gait(3.6, 10.0)])
    assert not ok, measured
    assert "bound Δf/2 (0.025, 0.05 Hz)" in why


def test_accuracy_check_fails_without_a_peak():
    slow, fast = _gait(3.55, 20.0), _gait(3.55, 10.0)
    fast["paper_method_fb1_hz"] = None
    ok, measured, why = accuracy_with_speed([slow, fast])
    assert not ok and "no peak" in measured and "—" in why


# ------------------------------------------------------------------ fig15: the jog's wording
def _jog(pm: float | None) -> dict:
    return {"paper_method_fb1_hz": pm, "resolution_hz": 1 / 10.01, "true_fb1_hz": 3.5919}


def test_jog_wording_follows_the_bin_found():
    d = 1 / 10.01
    nearest = _jog_measured(_jog(36 * d))
    assert "the bin nearest" in nearest and "lies 1 bin(s) below it" in nearest
    assert "one-bin tolerance" in nearest
    at_paper = _jog_measured(_jog(paper.JOG_IDENTIFIED_FB1_HZ))
    assert "1 bin(s) below the true" in at_paper and at_paper.endswith("the paper's bin")
    assert "tolerance" not in at_paper
    above = _jog_measured(_jog(37 * d))
    assert "1 bin(s) above the true" in above and "2 bin(s) below it" in above
    assert "tolerance" not in above
    assert _jog_measured(_jog(None)).startswith("no peak")


# ------------------------------------------------------------------ reasons from the numbers
def test_standing_noise_reason_names_what_was_lost():
    from pedsense.studies.parametric import _standing_noise_why

    # f_b3 still found and far over its floor: the reason the report gave for seed 0
    why = _standing_noise_why([True, True, True], [38.2, 24.1, 33.8], [34.2, 23.5, 28.5], -7.5)
    assert why.startswith("not a matter of criterion: f_b3 stands 28.5 dB")
    assert "f_b3 is only 7.5 dB below f_b1" in why
    why = _standing_noise_why([True, True, True], [32.0, 24.1, 32.4], [30.0, 23.5, 33.2], 0.7)
    assert "f_b3 stands 0.7 dB above f_b1" in why and "below" not in why
    # f_b1 lost instead (seed 2): the f_b3 story is not the reason
    why = _standing_noise_why([False, True, False], [38.0, 24.0, 20.0], [9.0, 20.0, 6.0], -7.5)
    assert why == "blind identification lost f_b1 at 20 % (9.0 dB over its floor, 38.0 dB clean)"
    # f_b3 found though barely over its floor: no "a peak any reading finds"
    why = _standing_noise_why([True, True, True], [38.0, 24.0, 20.0], [34.0, 20.0, 7.0], -7.5)
    assert "any reading" not in why and "only 7.0 dB" in why


def test_walking_noise_reason_follows_the_levels():
    from pedsense.studies.parametric import _walking_noise_why

    why = _walking_noise_why([False, True, False], [27.7, 32.2, 29.4], [11.0, 12.1, 11.1])
    assert "within 1.1 dB of each other" in why and "f_b2 and f_b3 stand higher" in why
    why = _walking_noise_why([True, True, False], [32.0, 28.0, 29.0], [18.0, 11.0, 9.0])
    assert "within" not in why and "stand higher" not in why


def test_isolated_mode_score_is_low_for_a_broad_mode_only():
    from pedsense.studies.common import isolated_mode_snr_db

    spec = hann_spectrum(np.zeros(2200), FS)
    broad = isolated_mode_snr_db(spec, 32.3, 0.0191)
    assert 12.0 < broad < 14.5  # the 13.5 dB the report once quoted for this mode
    assert isolated_mode_snr_db(spec, 32.3, 0.001) > 20.0  # a narrow line on the default floor


def test_damped_mode_reason_only_for_the_modes_not_visible():
    from pedsense.studies.parametric import _damped_invisible_why

    spec = hann_spectrum(np.zeros(2200), FS)
    modes, zetas = [3.57, 14.3, 32.3], [0.01, 0.01, 0.0191]
    why = _damped_invisible_why(spec, modes, zetas, [31.1, 13.9, 9.3], [True, True, False])
    assert why.startswith("f_b3 (ξ3 = 1.91 %") and "f_b1" not in why and "f_b2" not in why
    assert "does not report it either" in why
    why = _damped_invisible_why(spec, modes, zetas, [31.1, 8.0, 9.3], [True, True, True])
    assert why.startswith("f_b2 (ξ2 = 1.00 %") and "f_b3 (ξ3" in why and "reports it" in why


def test_walker_damping_reason_follows_the_control_run():
    from pedsense.studies.parametric import _walker_damping_why

    vis = {"0.01": [True], "0.02": [True], "0.05": [True]}
    snr = {"0.01": [25.0], "0.02": [22.0], "0.05": [19.0]}
    assert "ambient force's resonance" in _walker_damping_why(vis, snr, 4.9e-4, 4.1e-6)
    assert "walker's own force carries" in _walker_damping_why(vis, snr, 4.9e-4, 3e-4)
    vis = {"0.01": [False], "0.02": [True], "0.05": [False]}
    assert _walker_damping_why(vis, snr, 4.9e-4, 4.1e-6) == "f_b1 is not visible at ξ = 0.01 (25.0 dB)"


def test_missed_modes_say_what_identification_made_of_them():
    from pedsense.studies.parametric import missed_modes_text

    text = missed_modes_text([2.0, 8.0, 18.01], [None, None, None],
                             ["pacing k=1", "pacing k=4", None], 2.0, first=1)
    assert text == ("; blind misses f_b2 = 8.00 Hz = 4.00 f_p: its peak labelled pacing k=4; "
                    "f_b3 = 18.01 Hz = 9.01 f_p: no peak reported there")
    assert missed_modes_text([2.0, 8.0], [None, 8.0], [None, "bridge"], 2.0, first=1) == ""
    assert "f_p" not in missed_modes_text([2.0, 8.0], [None, None], [None, "unknown"], None)
