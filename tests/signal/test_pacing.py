"""Pacing estimate, harmonic labelling k f_p, blanking, baseline masking."""

import numpy as np
import pytest
from sigfixtures import damped_modes, recording, time_axis, walker

from pedsense.signal import estimate_pacing_hz, identify

RNG_NOISE = 2e-4


def _walk(fp, modes, seed=0, duration=22.0):
    t = time_axis(duration)
    x = walker(t, fp) + damped_modes(t, modes)
    x += RNG_NOISE * np.random.default_rng(seed).standard_normal(t.size)
    return recording(x)


@pytest.mark.parametrize("fp", [1.7, 2.0, 2.3, 2.5])
def test_pacing_rate_recovered(fp):
    est = estimate_pacing_hz(_walk(fp, [(3.71, 0.01, 0.0)]))
    assert est == pytest.approx(fp, rel=2e-3)


def test_no_pacing_for_a_standing_like_record_with_beam_modes():
    # simply supported beam: f2 = 4 f1, f3 = 9 f1 -- must not pass as a harmonic comb
    t = time_axis(22.0)
    f1 = 2.2
    x = damped_modes(t, [(f1, 0.01, 0.0), (4 * f1, 0.004, 0.0), (9 * f1, 0.002, 0.0)])
    x += RNG_NOISE * np.random.default_rng(0).standard_normal(t.size)
    assert estimate_pacing_hz(recording(x)) is None
    ident = identify(recording(x))
    assert ident.pacing_hz is None
    assert ident.bridge_frequencies_hz[0] == pytest.approx(f1, rel=1e-3)


def test_a_harmonic_split_into_sidebands_still_counts():
    # a moving phone sees a force harmonic through the mode shapes: the 2nd harmonic of a
    # 2.3 Hz gait as two lines 0.25 Hz either side of 4.6 Hz (none at the centre), more than
    # the +-1.5 bin tolerance away; the comb must still be found, and the lines are not modes
    t = time_axis(9.0)
    fp = 2.3
    x = (0.3 * np.sin(2 * np.pi * fp * t) + 0.05 * np.sin(2 * np.pi * 3 * fp * t + 1.4)
         + 0.08 * np.cos(2 * np.pi * 0.25 * t) * np.sin(2 * np.pi * 2 * fp * t + 0.7))
    x += damped_modes(t, [(1.57, 0.004, 0.0)])
    x += RNG_NOISE * np.random.default_rng(1).standard_normal(t.size)
    rec = recording(x)
    assert estimate_pacing_hz(rec) == pytest.approx(fp, rel=3e-3)
    ident = identify(rec)
    assert ident.pacing_hz == pytest.approx(fp, rel=3e-3)
    assert not any(4.2 < f < 5.0 or abs(f - 3 * fp) < 0.2 for f in ident.bridge_frequencies_hz)
    assert ident.bridge_frequencies_hz[0] == pytest.approx(1.57, rel=1e-2)


def test_harmonics_labelled_pacing_and_bridge_kept_out_of_them():
    rec = _walk(2.0, [(3.71, 0.01, 0.0), (14.3, 0.003, 0.0)])
    ident = identify(rec)
    assert ident.pacing_hz == pytest.approx(2.0, rel=1e-3)
    ks = {p.harmonic for p in ident.peaks if p.label == "pacing"}
    assert {1, 2, 3} <= ks
    for p in ident.peaks:
        if p.label == "pacing":
            assert abs(p.frequency_hz - p.harmonic * ident.pacing_hz) <= 0.12
    assert not any(abs(f - k * 2.0) < 0.12 for f in ident.bridge_frequencies_hz for k in (1, 2, 3))
    assert ident.bridge_frequencies_hz[0] == pytest.approx(3.71, rel=1e-3)
    assert any(abs(f - 14.3) < 0.01 for f in ident.bridge_frequencies_hz)


def test_without_blanking_the_second_harmonic_would_be_taken_for_the_bridge():
    """The failure that blanking prevents: the strongest non-bridge line below f_b1."""
    rec = _walk(1.7, [(3.9, 0.005, 0.0)])
    ident = identify(rec)
    assert ident.bridge_frequencies_hz[0] == pytest.approx(3.9, rel=1e-3)
    assert any(p.label == "pacing" and abs(p.frequency_hz - 3.4) < 0.01 for p in ident.peaks)


def test_baseline_masks_the_pedestrians_own_lines():
    t = time_axis(22.0)
    rng = np.random.default_rng(4)
    # the person's gait has a line at 2.9 Hz that is not a clean harmonic of anything
    own = 0.02 * np.sin(2 * np.pi * 2.9 * t)
    base = recording(own + RNG_NOISE * rng.standard_normal(t.size))
    bridge = recording(own + damped_modes(t, [(4.4, 0.01, 0.0)]) + RNG_NOISE * rng.standard_normal(t.size))
    blind = identify(bridge)
    assert blind.bridge_frequencies_hz[0] == pytest.approx(2.9, rel=1e-3)
    masked = identify(bridge, baseline=base)
    assert masked.bridge_frequencies_hz[0] == pytest.approx(4.4, rel=1e-3)
    assert any(p.label == "pacing" and abs(p.frequency_hz - 2.9) < 0.01 for p in masked.peaks)


def test_stride_lines_beside_a_step_comb_are_pacing_not_bridge():
    # a phone on the leg: step comb k f_p plus stride lines at 1.5, 2.5, 3.5 f_p
    fp = 1.7
    t = time_axis(22.0)
    x = walker(t, fp) + sum(a * np.sin(2 * np.pi * m * fp * t + m)
                            for m, a in ((1.5, 0.05), (2.5, 0.02), (3.5, 0.02)))
    x += damped_modes(t, [(7.3, 0.004, 0.0)]) + RNG_NOISE * np.random.default_rng(0).standard_normal(t.size)
    ident = identify(recording(x))
    assert ident.pacing_hz == pytest.approx(fp, rel=2e-3)
    stride = [p for p in ident.peaks if p.label == "pacing" and p.harmonic == 0]
    assert len(stride) == 3
    assert ident.bridge_frequencies_hz and min(abs(f - 7.3) for f in ident.bridge_frequencies_hz) < 0.01
    assert all(min(abs(f - m * fp) for m in (1.5, 2.5, 3.5)) > 0.1 for f in ident.bridge_frequencies_hz)
    # a single odd half-multiple is not a stride comb: a mode there stays a bridge mode
    y = walker(t, fp) + damped_modes(t, [(1.5 * fp, 0.01, 0.0)])
    y += RNG_NOISE * np.random.default_rng(1).standard_normal(t.size)
    ident = identify(recording(y))
    assert any(abs(f - 1.5 * fp) < 0.01 for f in ident.bridge_frequencies_hz)


def test_a_wandering_cadence_widens_the_blank_with_the_order():
    """A real step rate drifts over a long walk: line k spreads k times as far as f_p.

    Synthetic gait only (no bridge): pacing 1.8 Hz wandering +-3 % over a 180 s walk,
    harmonics 1..8. The fixed +-0.12 Hz blank would leave the wings of the high
    harmonics as "bridge" peaks; the order-scaled blank labels them pacing.
    A steady comb of the same lines is not flagged.
    """
    from pedsense.signal.pacing import cadence_wander_hz

    t = time_axis(180.0)
    fp0 = 1.8
    rng = np.random.default_rng(2)
    # a smooth random drift of the step rate (time scale ~10 s), 2 % rms
    drift = np.convolve(rng.standard_normal(t.size), np.hanning(2001), mode="same")
    fp_t = fp0 * (1 + 0.02 * drift / drift.std())
    phase = 2 * np.pi * np.cumsum(fp_t) * (t[1] - t[0])
    amps = (0.5, 0.2, 0.12, 0.08, 0.05, 0.04, 0.03, 0.02)
    gait = sum(a * np.sin((k + 1) * phase + k) for k, a in enumerate(amps))
    rec = recording(gait + 2e-3 * rng.standard_normal(t.size))
    ident = identify(rec)
    assert ident.pacing_hz == pytest.approx(fp0, rel=0.03)
    assert any("cadence wanders" in n for n in ident.notes)
    assert ident.bridge_frequencies_hz == ()
    # ... and it says why: nothing rises far enough above the floor outside the comb
    why = [n for n in ident.notes if n.startswith("no bridge mode")]
    assert len(why) == 1 and "a bridge mode needs" in why[0] and "walker's phone" in why[0]
    # a person declared standing while someone walks past gets no walker's advice
    still = [n for n in identify(rec, activity="standing").notes if n.startswith("no bridge")]
    assert len(still) == 1 and "walker" not in still[0]
    steady = recording(walker(t, fp0, amps) + 2e-3 * rng.standard_normal(t.size))
    s = identify(steady)
    assert not any("cadence wanders" in n for n in s.notes)
    from pedsense.signal import spectrum
    from pedsense.signal.peaks import noise_floor
    sp = spectrum(steady)
    from pedsense.signal.pacing import PacingEstimate

    comb = PacingEstimate(fp0, tuple((k, k * fp0, 30.0) for k in (1, 2, 3)), 0.0)
    assert cadence_wander_hz(sp, noise_floor(sp), comb) == (0.0, fp0, 0.0)


def test_a_wandering_comb_does_not_take_a_bridge_mode_beside_a_stride_multiple():
    """The stride-line window widens with the cadence's wander but stops at 1.5 % of the
    line: a 30 dB mode 1.6 % off 3.5 f_p stays a bridge candidate."""
    from pedsense.signal.pacing import PacingEstimate, with_stride_lines
    from pedsense.signal.types import Peak

    comb = PacingEstimate(pacing_hz=2.0, harmonics=((1, 2.0, 40.0), (2, 4.0, 30.0)),
                          score_db=60.0, wander_hz=0.035, wander_centre_hz=2.0)
    db = lambda x: 10 ** (x / 20)  # noqa: E731
    peaks = [Peak(3.0, 1.0, db(20)), Peak(5.0, 1.0, db(13)), Peak(6.89, 1.0, db(30)),
             Peak(9.0, 1.0, db(13))]
    lines = with_stride_lines(comb, peaks, 0.01, band_hz=(1.0, 40.0)).stride_lines_hz
    assert 3.0 in lines and 6.89 not in lines


def test_a_record_with_a_mode_has_no_why_not_note():
    """The "no bridge mode" note is for empty results only; white noise alone gets it without
    the walker's advice (no gait comb)."""
    rng = np.random.default_rng(4)
    t = time_axis(30.0)
    ident = identify(recording(np.sin(2 * np.pi * 3.6 * t) * np.exp(-0.02 * t)
                               + 1e-3 * rng.standard_normal(t.size)))
    assert ident.bridge_frequencies_hz and not any(n.startswith("no bridge mode")
                                                   for n in ident.notes)
    noise = identify(recording(rng.standard_normal(t.size)))
    why = [n for n in noise.notes if n.startswith("no bridge mode")]
    assert noise.bridge_frequencies_hz == () and len(why) == 1
    assert "walker" not in why[0]


def test_a_comb_whose_fundamental_sits_a_bin_off_is_centred_on_its_second_harmonic():
    """The peaks of a 9.6 s walker's record (crowd trial 93 of seed 31337: pacing 2.241 Hz on a
    2.51 Hz bridge, 0.104 Hz resolution): the fundamental's peak at 2.258 Hz is pulled towards
    the bridge's resonance, and 3 x 2.258 Hz misses the third harmonic's broad top (6.618 Hz)
    by 0.2 mHz beyond its +-1.5 bin window. Centred on half the second harmonic (2.24 Hz) the
    comb is found (without it, the pacing line was reported as a bridge mode); f_p is then the
    SNR-weighted fit through the lines, which the 57 dB fundamental dominates (2.2495 Hz)."""
    from pedsense.signal.pacing import find_pacing
    from pedsense.signal.types import Peak, Spectrum

    res = 1 / 9.63
    f = np.arange(0, 50.0, res)
    spec = Spectrum(f, np.ones_like(f), res, res, "amplitude", "hann", 100.0, 963)
    peaks = [Peak(fr, 10 ** (db / 20), 10 ** (db / 20)) for fr, db in
             [(2.258, 57.1), (2.577, 31.0), (4.48, 31.5), (6.618, 21.5), (10.218, 9.6)]]
    est = find_pacing(spec, peaks, np.ones_like(f), band_hz=(1.0, 45.0))
    assert est is not None
    assert est.pacing_hz == pytest.approx(2.2495, abs=0.001)
    assert {k for k, _, _ in est.harmonics} >= {1, 2, 3}


def test_the_stride_rate_is_a_stride_line_and_need_not_be_the_strong_one():
    """An arm or a leg swings once per stride: the stride rate 0.5 f_p is a line too. Here
    the strong stride line is 0.5 f_p (1.5 f_p only 12 dB): until 2026-12-15 no
    stride comb was found (1.5 f_p had to reach 15 dB) and 0.5, 1.5, 2.5 f_p were reported
    as bridge modes; now all three are pacing (harmonic 0) and the bridge mode stays."""
    fp = 2.3
    t = time_axis(22.0)
    x = walker(t, fp) + sum(a * np.sin(2 * np.pi * m * fp * t + m)
                            for m, a in ((0.5, 0.08), (1.5, 0.004), (2.5, 0.01)))
    x += damped_modes(t, [(7.3, 0.004, 0.0)]) + RNG_NOISE * np.random.default_rng(2).standard_normal(t.size)
    ident = identify(recording(x), activity="walking")
    assert ident.pacing_hz == pytest.approx(fp, rel=2e-3)
    stride = sorted(p.frequency_hz / fp for p in ident.peaks if p.label == "pacing" and p.harmonic == 0)
    assert [round(m, 1) for m in stride] == [0.5, 1.5, 2.5], stride
    assert all(min(abs(f - m * fp) for m in (0.5, 1.5, 2.5)) > 0.1 for f in ident.bridge_frequencies_hz)
    assert any(abs(f - 7.3) < 0.01 for f in ident.bridge_frequencies_hz)


def test_a_comb_on_twice_the_cadence_gives_way_to_the_cadence():
    """Odd step harmonics weak, even ones strong, and the cadence's own line there: a comb on
    2 f_p covers more strong lines within 25 Hz than f_p's eight harmonics, and used to win
    (the cadence then reported as a bridge mode). The lines at f_p and 3 f_p, which 2 f_p
    does not explain, make the finer comb the cadence. Its lines go on past the eight
    harmonics the comb scores (a real gait's do): 9-12 f_p are pacing too, not bridge modes."""
    fp = 1.7
    t = time_axis(22.0)
    amps = (0.05, 0.3, 0.004, 0.2, 0.003, 0.15, 0.003, 0.1, 0.002, 0.08, 0.002, 0.06)
    x = sum(a * np.sin(2 * np.pi * (k + 1) * fp * t + 0.7 * k) for k, a in enumerate(amps))
    x += RNG_NOISE * np.random.default_rng(3).standard_normal(t.size)
    ident = identify(recording(x), activity="walking")
    assert ident.pacing_hz == pytest.approx(fp, rel=2e-3)
    assert not any(abs(f / fp - round(f / fp)) < 0.02 for f in ident.bridge_frequencies_hz)
    high = {p.harmonic for p in ident.peaks if p.label == "pacing" and p.frequency_hz > 8.5 * fp}
    assert {10, 12} <= high


def test_a_peak_between_overlapping_blanks_takes_the_nearest_line_s_number():
    """A wandering cadence widens line k's blank k times, so the high lines' blanks overlap:
    a peak there is labelled the nearest blanked line. user1's 22.96 Hz, 0.03 Hz from 13.5 c
    (a stride line where odd multiples of f_p/2 are blanked), had been labelled harmonic 14."""
    from pedsense.signal.pacing import PacingEstimate, harmonic_of

    c, w = 1.7, 0.058
    comb = PacingEstimate(pacing_hz=c, harmonics=tuple((k, k * c, 20.0) for k in range(1, 9)),
                          score_db=100.0, wander_hz=w, wander_centre_hz=c, open_ended=True)
    legged = PacingEstimate(**{**comb.__dict__, "stride_lines_hz": (0.5 * c,)})
    near_stride, near_14 = 13.5 * c + 0.03, 14 * c - 0.2
    # inside harmonic 14's widened blank either way
    assert harmonic_of(near_stride, comb, 0.12) == 14
    assert harmonic_of(near_14, comb, 0.12) == 14
    # with the odd multiples of f_p/2 blanked too, the nearer line names it
    assert harmonic_of(near_stride, legged, 0.12) == 0
    assert harmonic_of(near_14, legged, 0.12) == 14
    assert harmonic_of(8 * c + 0.01, legged, 0.12) == 8  # on the comb: the harmonic
