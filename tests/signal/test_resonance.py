"""A bridge mode inside a walker's pacing blank, read from the line's build-up (step 5c)."""

from __future__ import annotations

import importlib

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from pedsense.errors import InputError
from pedsense.signal.resonance import _response_dfts, fit_resonant_line

identify = importlib.import_module("pedsense.signal.identify")  # the module (the package re-exports the function)

FS = 100.0


def _integrated_response(duration_s: float, line_hz: float, f_hz: float, xi: float,
                         phase: float, acceleration: bool = True) -> np.ndarray:
    """What the phone sees of a mode driven through the crossing: q(t) sin(pi t / T), or its
    second derivative, with q'' + 2 xi W q' + W^2 q = sin(pi t/T) cos(w t - phase) from rest,
    integrated numerically (independent of the closed form under test)."""
    om, w = 2 * np.pi * f_hz, 2 * np.pi * line_hz
    t = np.arange(int(round(duration_s * FS))) / FS

    def force(tt):
        return np.sin(np.pi * tt / duration_s) * np.cos(w * tt - phase)

    def rhs(tt, y):
        return [y[1], force(tt) - 2 * xi * om * y[1] - om * om * y[0]]

    sol = solve_ivp(rhs, (0.0, t[-1]), [0.0, 0.0], t_eval=t, rtol=1e-10, atol=1e-13,
                    method="DOP853")
    q, qd = sol.y
    a = np.pi / duration_s
    env, env_d, env_dd = np.sin(a * t), a * np.cos(a * t), -a * a * np.sin(a * t)
    if not acceleration:
        return q * env
    qdd = force(t) - 2 * xi * om * qd - om * om * q
    return qdd * env + 2 * qd * env_d + q * env_dd


@pytest.mark.parametrize("acceleration", [False, True])
def test_closed_form_response_matches_numerical_integration(acceleration):
    duration, line = 12.0, 3.0
    n = int(duration * FS)
    f_all = np.fft.rfftfreq(n, 1 / FS)
    near = np.abs(f_all - line) <= 6 / duration
    freqs, xis = np.array([2.95, 3.04]), np.array([0.01, 0.02])
    re, im = _response_dfts(n, 1 / FS, line, freqs, xis, f_all[near], acceleration=acceleration)
    for j, (f, xi) in enumerate(zip(freqs, xis, strict=True)):
        for phase, got in ((0.0, re[j]), (np.pi / 2, im[j])):
            x = _integrated_response(duration, line, f, xi, phase, acceleration)
            ref = np.fft.rfft(np.hanning(n) * x)[near]
            assert np.max(np.abs(got - ref)) < 1e-6 * np.max(np.abs(ref))


@pytest.mark.parametrize("offset_bins", [-0.8, -0.3, 0.4, 0.9])
def test_a_mode_beside_a_line_is_found_from_its_build_up(offset_bins):
    """A steady tone plus the crossing response of a mode `offset_bins` from it, white noise
    40 dB under the tone's spectral level: the fit finds the mode to 0.1 bin, 20+ dB
    better than the tone alone."""
    duration, line, xi = 20.0, 4.0, 0.008
    f_mode = line + offset_bins / duration
    t = np.arange(int(duration * FS)) / FS
    resp = _integrated_response(duration, line, f_mode, xi, 0.4)
    x = 0.02 * np.sin(2 * np.pi * line * t + 1.0) + resp * (0.2 / np.max(np.abs(resp)))
    x = x + 1e-4 * np.random.default_rng(3).standard_normal(t.size)
    fit = fit_resonant_line(x, FS, line)
    assert abs(fit.frequency_hz - f_mode) * duration < 0.1
    assert fit.damping_ratio in (0.005, 0.01)  # the grid values either side of 0.8 %
    assert fit.gain_db >= identify.RESONANCE_GAIN_DB
    assert abs(fit.offset_bins) <= identify.RESONANCE_MAX_OFFSET_BINS


def test_a_line_far_from_every_mode_is_not_called_resonant():
    """The same crossing with the mode 8 bins away: inside the fit's band only the
    quasi-static, sin^2-modulated line is left, which the fit puts at the grid's edge."""
    duration, line = 20.0, 4.0
    t = np.arange(int(duration * FS)) / FS
    resp = _integrated_response(duration, line, line + 8 / duration, 0.008, 0.4)
    x = 0.02 * np.sin(2 * np.pi * line * t + 1.0) + resp * (0.2 / np.max(np.abs(resp)))
    x = x + 1e-4 * np.random.default_rng(3).standard_normal(t.size)
    fit = fit_resonant_line(x, FS, line)
    assert (fit.gain_db < identify.RESONANCE_GAIN_DB
            or abs(fit.offset_bins) > identify.RESONANCE_MAX_OFFSET_BINS)


def test_bad_input_is_an_error():
    with pytest.raises(InputError, match="needs a finite 1-D record of at least 16 samples"):
        fit_resonant_line(np.full(100, np.nan), FS, 3.0)
    with pytest.raises(InputError, match="line 49.9 Hz too close to 0 Hz or Nyquist"):
        fit_resonant_line(np.zeros(1000), FS, 49.9)


def identify_module():
    import importlib

    return importlib.import_module("pedsense.signal.identify")


def _walk(f1_over_2fp: float, seed: int):
    """A 75 kg walker (normal gait, 2 Hz, 1.5 m/s) crossing a 40 m span whose f_b1 is
    ``f1_over_2fp`` times the second pacing harmonic."""
    from pedsense.model import Footbridge
    from pedsense.simulate import Scenario, simulate

    span, m = 40.0, 210.0
    ei = m * (2 * span ** 2 * 4.0 * f1_over_2fp / np.pi) ** 2  # simply supported closed form
    bridge = {"length_m": span, "flexural_rigidity_Nm2": ei, "mass_per_length_kgm": m,
              "elements": 10, "damping_ratio": 0.012}
    sim = simulate(Scenario.from_dict({
        "bridge": bridge, "ambient": {"force_std_N": 1.0, "seed": seed},
        "noise": {"level": 0.03, "seed": seed + 1}, "simulation": {"sample_rate_hz": 100.0},
        "pedestrians": [{"activity": "walking", "mass_kg": 75.0, "gait": "normal"}],
    }))
    return sim.recording(0), float(Footbridge(**bridge).frequencies_hz[0])


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_a_resonant_walker_reports_the_mode_in_its_line(seed):
    """f_b1 0.4 % below 2 f_p, inside the pacing blank: before step 5c the blind record had
    no mode within 1 % (measured: none on these seeds); now the line's mode is reported,
    within 1 % and within 1.96 of its stated sigma."""
    rec, f1 = _walk(0.996, seed)
    r = identify.identify(rec, use_metadata=False)
    assert r.pacing_hz == pytest.approx(2.0, abs=0.01)
    res = [m for m in r.modes if m.source == "resonant-line"]
    assert len(res) == 1
    m = res[0]
    assert abs(m.frequency_hz / f1 - 1) < 0.01
    assert abs(m.frequency_hz - f1) <= 1.96 * m.uncertainty_hz
    assert m.bin_frequency_hz == pytest.approx(2 * r.pacing_hz, abs=1e-9)
    assert any("resonant walker" in n for n in r.notes)
    # its noise p-value is the rule's measured false-alarm rate over the lines tried (at
    # least this one, at most every harmonic from 2 f_p to the band's top), not the p-value
    # of the line's own SNR (< 1e-10 here)
    rate = identify_module().RESONANCE_FALSE_RATE
    n_max = int(r.band_hz[1] / r.pacing_hz)
    assert rate <= m.noise_p_value <= 1 - (1 - rate) ** n_max
    # the line itself stays a pacing peak
    line = min(r.peaks, key=lambda p: abs(p.frequency_hz - 2 * r.pacing_hz))
    assert line.label == "pacing"


def test_a_walker_off_resonance_reports_no_resonant_line():
    rec, f1 = _walk(1.07, 1)
    r = identify.identify(rec, use_metadata=False)
    assert r.pacing_hz == pytest.approx(2.0, abs=0.01)  # the normal gait's 2 Hz
    assert not [m for m in r.modes if m.source == "resonant-line"]
    # f_b1 is 7 % above 2 f_p, outside the blank: an ordinary mode near the FE value
    assert any(abs(f / f1 - 1) < 0.01 for f in r.bridge_frequencies_hz), (f1, r.bridge_frequencies_hz)


@pytest.mark.parametrize("noise", [0.0, 0.01])
def test_two_pedestrians_example_reports_no_misread_line_and_keeps_mode_2(noise):
    """`examples/two-pedestrians.toml`: the walker enters 2 s into the record, so the record
    is not one crossing, and the resonance model read its 2 f_p line as a mode at 3.97 Hz
    beside the real f_b1 (3.53 Hz found). Without measurement noise the phone reads exactly
    zero until the walker enters, and identify now analyses only the rest (one crossing);
    with noise it cannot know, and the isolation rule drops the misread mode. Mode 2 (FE
    14.37 Hz) used to be blanked by a ripple 1.45 % off 7 f_p that the comb accepted as
    harmonic 7; an observed harmonic now counts only near k f_p."""
    import tomllib
    from pathlib import Path

    from pedsense.model import Footbridge
    from pedsense.simulate import Scenario, simulate

    d = tomllib.loads((Path(__file__).parents[2] / "examples" / "two-pedestrians.toml").read_text())
    if noise:
        d["noise"] = {"level": noise, "seed": 5}
    sim = simulate(Scenario.from_dict(d))
    walker = [p["activity"] for p in d["pedestrians"]].index("walking")
    r = identify.identify(sim.recording(walker), use_metadata=False)
    assert not [m for m in r.modes if m.source == "resonant-line"]
    trimmed = any("exactly still for its first 1.8" in n for n in r.notes)
    vetoed = any("not reported" in n for n in r.notes)
    assert (trimmed, vetoed) == ((True, False) if not noise else (False, True)), r.notes
    f2 = float(Footbridge(**d["bridge"]).frequencies_hz[1])
    assert any(abs(f / f2 - 1) < 0.015 for f in r.bridge_frequencies_hz), (f2, r.bridge_frequencies_hz)


def test_the_resonant_line_fit_can_be_switched_off():
    """`resonant_lines=False` (what `pedsense ingest --quick` passes) skips step 5c."""
    from pedsense.crowd.aggregate import QUICK_IDENTIFY_OPTIONS

    rec, _ = _walk(0.996, 1)
    assert [m for m in identify.identify(rec, use_metadata=False).modes
            if m.source == "resonant-line"]
    r = identify.identify(rec, use_metadata=False, **QUICK_IDENTIFY_OPTIONS)
    assert not [m for m in r.modes if m.source == "resonant-line"]
