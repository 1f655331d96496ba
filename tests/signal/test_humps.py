"""Camel humps of a moving sensor: f_n -+ n v/(2L) around a trough, midpoint = bridge frequency."""

import numpy as np
import pytest
from sigfixtures import FS, ambient_mode, moving_sensor_mode, recording, time_axis

from pedsense.signal import identify, spectrum
from pedsense.signal.humps import find_hump_pairs
from pedsense.signal.peaks import find_peaks, noise_floor

SPAN, SPEED = 33.0, 1.5


def _crossing(modes, seed=0, noise=1e-5):
    t = time_axis(SPAN / SPEED)
    x = sum(moving_sensor_mode(t, f, n, SPEED, SPAN, a) for f, n, a in modes)
    x = x + noise * np.random.default_rng(seed).standard_normal(t.size)
    return recording(x)


@pytest.mark.parametrize(("f", "n"), [(14.373, 2), (20.0, 2), (32.353, 3), (25.0, 4)])
def test_hump_pair_found_at_the_closed_form_positions(f, n):
    rec = _crossing([(f, n, 0.01)])
    s = spectrum(rec)
    fl = noise_floor(s)
    pairs = find_hump_pairs(s, find_peaks(s, floor=fl, min_snr_db=20), speed_mps=SPEED, span_m=SPAN)
    assert len(pairs) == 1
    h = pairs[0]
    assert h.order == n
    # midpoint within a tenth of a bin; the humps straddle f at about n v/(2L)
    assert abs(h.midpoint_hz - f) < 0.1 * s.resolution_hz
    assert h.left.frequency_hz < f < h.right.frequency_hz
    half = n * SPEED / (2 * SPAN)
    assert (h.right.frequency_hz - h.left.frequency_hz) / 2 == pytest.approx(half, rel=0.45 if n == 2 else 0.05)
    assert h.trough_depth_db > 3


def test_identify_reports_midpoint_with_and_without_speed_and_span():
    f1, f2, f3 = 3.593, 14.373, 32.353
    rec = _crossing([(f1, 1, 0.02), (f2, 2, 0.005), (f3, 3, 0.003)])
    for hints in ({"activity": "walking", "speed_mps": SPEED, "span_m": SPAN}, {"activity": "walking"}):
        ident = identify(rec, **hints)
        fb = ident.bridge_frequencies_hz
        assert fb[0] == pytest.approx(f1, rel=5e-4)
        for f in (f2, f3):
            assert min(abs(np.array(fb) - f)) / f < 3e-4
        assert sum(p.label == "hump" for p in ident.peaks) == 4
        assert {m.source for m in ident.modes} == {"peak", "hump-pair"}


def test_fixed_sensor_does_not_pair_peaks():
    t = time_axis(22.0)
    x = np.sin(2 * np.pi * 10.0 * t) + np.sin(2 * np.pi * 10.1 * t)
    ident = identify(recording(x + 1e-5 * np.random.default_rng(0).standard_normal(t.size)),
                     activity="standing")
    assert not any(p.label == "hump" for p in ident.peaks)


def test_a_pair_whose_order_puts_mode_1_below_the_band_is_unpaired():
    # a pair of "order 3" at 5.2 Hz would be mode 3 of a bridge with f_1 = 0.58 Hz, below the
    # 1 Hz band: with no single-peak mode below it, it is unconfirmed and not a mode
    rec = _crossing([(5.2, 3, 0.005)])
    ident = identify(rec, activity="walking")
    assert not any(m.source == "hump-pair" for m in ident.modes)
    assert any("unpaired" in n for n in ident.notes)
    # mode 2's humps alone are consistent (mode 1 near 14.373 / 4 = 3.59 Hz): kept as a pair
    f2 = 14.373
    ident = identify(_crossing([(f2, 2, 0.005)]), activity="walking")
    pair = [m for m in ident.modes if m.source == "hump-pair"]
    assert len(pair) == 1 and pair[0].frequency_hz == pytest.approx(f2, rel=3e-4)


def test_a_pair_that_disagrees_with_the_lower_modes_is_unpaired():
    """A pair's order n says it is mode n, near n^2 f_1 on a simply supported span: a pair at
    25 Hz of "order 3" beside a single-peak mode 1 at 3.59 Hz would need f_1 near 2.8 Hz
    (measured before: two sub-threshold noise peaks paired into a "mode" at 43.6 Hz)."""
    from pedsense.signal.humps import HumpPair
    from pedsense.signal.identify import _pair_order_consistent
    from pedsense.signal.types import Peak

    def pair(mid, n):
        return HumpPair(left=Peak(mid - 0.1, 1.0, 20.0), right=Peak(mid + 0.1, 1.0, 20.0),
                        order=n, trough_depth_db=6.0)

    assert _pair_order_consistent(pair(32.35, 3), [3.59])        # 32.35 / 9 = 3.59
    assert _pair_order_consistent(pair(14.37, 2), [3.59])        # 14.37 / 4
    assert not _pair_order_consistent(pair(25.0, 3), [3.59])     # 2.78 or 11.1 Hz expected
    assert not _pair_order_consistent(pair(43.6, 5), [3.59])     # 1.74, 6.98, 15.7 or 27.9 Hz
    assert _pair_order_consistent(pair(25.0, 3), [])             # nothing below: left alone
    # in a whole identification: mode 3's pair kept, the 25 Hz pair unpaired (its humps,
    # strong here, are then judged as single peaks like any other)
    rec = _crossing([(3.593, 1, 0.02), (32.353, 3, 0.003), (25.0, 3, 0.003)])
    ident = identify(rec, activity="walking", speed_mps=SPEED, span_m=SPAN)
    pairs = [m.frequency_hz for m in ident.modes if m.source == "hump-pair"]
    assert len(pairs) == 1 and pairs[0] == pytest.approx(32.353, abs=0.02)
    assert any("unpaired" in n for n in ident.notes)


def _damped_crossing(seed):
    """A crossing phone's record of an ambient-excited span: mode 1 (1 % damped) times
    sin(pi t/T), mode 2 (14.373 Hz, 1.5 % damped) times sin(2 pi t/T), 2 % white noise.
    Returns the record, mode 2's exact (discrete filter) frequency and T."""
    t = time_axis(SPAN / SPEED)
    duration = t.size / FS
    rng = np.random.default_rng(seed)
    q1, _ = ambient_mode(seed, 3.593, 0.01, duration, noise=0.0, rng=rng)
    q2, f_true = ambient_mode(seed, 14.373, 0.015, duration, noise=0.0, rng=rng)
    x = (np.sin(np.pi * t / duration) * q1 / np.std(q1)
         + 0.5 * np.sin(2 * np.pi * t / duration) * q2 / np.std(q2)
         + 0.02 * rng.standard_normal(t.size))
    return recording(x), f_true, duration


def test_a_damped_modes_humps_are_fitted_not_halved():
    """Mode 2 of an ambient-excited span, 1.5 % damped, seen from a crossing phone: its
    half-bandwidth (xi f T = 4.7 bins) exceeds the split (one bin either side), so each hump is
    a cluster of random ripples and the two top ripples wander. The split single-mode fit
    (``fit_mode(split_hz=...)``) uses the whole pair. Measured on these 60 records (25 with
    a pair at mode 2): median |error| 0.62 bin against 1.89 for the humps' midpoint (the
    estimate before, which fails this test), and 92 % of the errors within +-1.96 u (the
    midpoint's own uncertainty covered 48 % of 98 pairs on dev validation walks).

    The uncertainty is also bounded from above: an honest sigma leaves some errors outside
    +-1.96 u and puts the median |error| / u near 0.674 (half-normal median). Measured here:
    23 of 25 covered, median |error| / u 0.42 (0.72 on the dev walks); an uncertainty five
    times too wide gives 100 % and 0.08."""
    fit_err, mid_err, covered, z = [], [], [], []
    for seed in range(60):
        rec, f_true, duration = _damped_crossing(seed)
        ident = identify(rec, activity="walking", speed_mps=SPEED, span_m=SPAN)
        pair = [m for m in ident.modes
                if m.source == "hump-pair" and abs(m.frequency_hz / f_true - 1) < 0.03]
        humps = [p.frequency_hz for p in ident.peaks
                 if p.label == "hump" and abs(p.frequency_hz / f_true - 1) < 0.05]
        if not pair or len(humps) != 2:
            continue
        err = pair[0].frequency_hz - f_true
        fit_err.append(abs(err) * duration)
        mid_err.append(abs(np.mean(humps) - f_true) * duration)
        covered.append(abs(err) <= 1.96 * pair[0].uncertainty_hz)
        z.append(abs(err) / pair[0].uncertainty_hz)
    assert len(fit_err) >= 15
    assert np.median(fit_err) < 0.7 * np.median(mid_err)
    assert 0.85 <= np.mean(covered) <= 0.98
    assert 0.25 < np.median(z) < 1.2


def test_one_mode_is_reported_once():
    """Another ripple of a damped mode's cluster, fitted on its own, or a second pair, can
    converge on the mode a hump pair already gives: 6 of these 60 records listed mode 2
    twice (within 1.5 bins) before the rule, none after. Unit check of the rule: the pair
    wins over a single mode, the stronger single over a weaker one, and modes 2 bins apart
    are both kept."""
    from pedsense.signal.identify import DUPLICATE_MODE_BINS, _one_report_per_mode
    from pedsense.signal.types import BridgeMode

    for seed in range(60):
        rec, _, duration = _damped_crossing(seed)
        f = np.array(identify(rec, activity="walking", speed_mps=SPEED,
                              span_m=SPAN).bridge_frequencies_hz)
        assert np.all(np.diff(f) > DUPLICATE_MODE_BINS / duration)

    res = 0.05
    pair = (object(), BridgeMode(14.37, 0.02, 10.0, "hump-pair"))
    singles = {0: BridgeMode(14.38, 0.01, 50.0, "response-fit"),   # 0.2 bin from the pair
               1: BridgeMode(20.00, 0.01, 40.0, "response-fit"),
               2: BridgeMode(20.06, 0.01, 30.0, "peak"),           # 1.2 bins: a duplicate
               3: BridgeMode(20.16, 0.01, 20.0, "peak")}           # 3.2 bins: kept
    kept, kept_pairs = _one_report_per_mode(singles, [pair], res)
    assert kept_pairs == [pair]
    assert sorted(kept) == [1, 3]


def test_a_ripple_inside_a_fitted_pair_is_not_a_second_mode():
    """A newcomer's paper-bridge walk (61 kg, 0.5 % damping, ambient seed 1) listed f_b2 twice:
    the hump pair at 14.385 Hz and a 19.6 dB ripple of the same cluster at 14.515 Hz, 3.03
    bins away (beyond the one-report rule's 1.5 bins). A fitted pair now takes the weaker
    single modes inside its response, as a fitted cluster does. Unit check: the reach is
    max(2 half-bandwidths, 3 bins) from either line f +- n s1 / 2, only weaker peaks go, and a
    pair fitted as a tone (no lines) takes nothing."""
    from pedsense.signal.humps import HumpPair
    from pedsense.signal.identify import _inside_pair_responses
    from pedsense.signal.types import BridgeMode, Peak

    res = 0.043
    db = lambda x: 10 ** (x / 20)  # noqa: E731
    pair = HumpPair(Peak(14.285, 1.0, db(23.0)), Peak(14.406, 1.0, db(26.6)), 2, 3.0, res)
    fit = (BridgeMode(14.385, 0.03, db(23.0), "hump-pair"), (14.34, 14.43), 0.031)
    peaks = [Peak(14.515, 1.0, db(19.6)),   # 0.085 Hz from the upper line: inside
             Peak(14.60, 1.0, db(19.6)),    # 0.17 Hz: outside 3 bins (0.129 Hz)
             Peak(14.50, 1.0, db(27.0)),    # inside, but stronger than both humps
             Peak(3.60, 1.0, db(30.0))]
    singles = {i: BridgeMode(p.frequency_hz, 0.03, p.snr, "peak") for i, p in enumerate(peaks)}
    assert _inside_pair_responses(peaks, singles, [(pair, fit)], res) == {0}
    tone = (fit[0], (), 0.0)
    assert _inside_pair_responses(peaks, singles, [(pair, tone)], res) == set()

    from pedsense.simulate import Scenario, simulate

    sim = simulate(Scenario.from_dict({
        "bridge": {"length_m": 33.0, "flexural_rigidity_Nm2": 1.389e9,
                   "mass_per_length_kgm": 224.0, "elements": 10, "damping_ratio": 0.005},
        "ambient": {"force_std_N": 1.0, "seed": 1},
        "simulation": {"sample_rate_hz": 100.0, "solver": "coupled", "duration_s": 25.0},
        "pedestrians": [{"activity": "walking", "gait": "normal", "mass_kg": 61.0}]}))
    ident = identify(sim.recording(0), use_metadata=False)
    f2 = sim.truth["bridge_frequencies_hz"][1]
    near = [m for m in ident.modes if abs(m.frequency_hz / f2 - 1) <= 0.02]
    assert [m.source for m in near] == ["hump-pair"], ident.modes
    assert abs(near[0].frequency_hz / f2 - 1) <= 0.005
    assert any("inside a fitted hump pair's response" in n for n in ident.notes)


def test_pair_p_value_is_calibrated_on_white_noise():
    """A hump pair's noise p-value is that of a pair, not of its weaker hump alone.

    On white noise (seeds other than the calibration's), the share of records whose most
    significant gated pair (weaker >= 8 dB, stronger >= 10 dB: identify's default gates) has
    p <= alpha is alpha. The earlier rule, the weaker hump's lone-peak p-value, gave p = 1 to
    every such pair below 9 dB and over 0.5 to almost all of them.
    """
    from pedsense.signal.humps import pair_false_alarm_probability
    from pedsense.signal.identify import band_bins
    from pedsense.signal.peaks import resolve_band

    duration = 12.0
    rng = np.random.default_rng(20261215)
    best = []
    for _ in range(500):
        x = rng.standard_normal(int(duration * FS))
        s = spectrum(recording(x))
        band = resolve_band(s, None)
        peaks = find_peaks(s, band_hz=band, floor=noise_floor(s), min_snr_db=6.0)
        pairs = [h for h in find_hump_pairs(s, peaks, crossing_s=duration)
                 if min(h.left.snr_db, h.right.snr_db) >= 8.0
                 and max(h.left.snr_db, h.right.snr_db) >= 10.0]
        n = band_bins(s, band)
        best.append(min((pair_false_alarm_probability(h, n, 1.0 / s.resolution_hz)
                         for h in pairs), default=1.0))
    best = np.array(best)
    # measured on 1 000 records of 5-40 s: 0.6-1.2 % at 0.01, 4.1-5.5 % at 0.05, 7.9-10.3 % at
    # 0.1 (5 s: the gates themselves stop at p ~ 0.08)
    assert np.mean(best <= 0.01) <= 0.025
    assert 0.025 <= np.mean(best <= 0.05) <= 0.085
    assert 0.06 <= np.mean(best <= 0.1) <= 0.15


def test_identify_gives_a_weak_pair_its_pair_p_value():
    """identify's hump-pair modes carry the pair's p-value: on white noise called a walk, the
    reported pairs' p-values are conservative (the order check drops some noise pairs) but
    not the lone-peak 1 of the weaker hump."""
    from pedsense.signal.peaks import false_alarm_probability

    rng = np.random.default_rng(7)
    pair_p, lone_p = [], []
    for _ in range(150):
        # at a bridge's level (0.01 m/s^2): 1 m/s^2 of broadband motion would be a walker's own
        # gait (identify.GAIT_MOTION_BESIDE_LINE_RMS_MPS2), whose modes take the gait's p-value
        x = 0.01 * rng.standard_normal(int(22.0 * FS))
        ident = identify(recording(x), activity="walking")
        for m in ident.modes:
            if m.source == "hump-pair":
                pair_p.append(m.noise_p_value)
                lone_p.append(false_alarm_probability(20 * np.log10(m.snr), 44.0 * 22.0, 22.0))
    assert len(pair_p) >= 5
    pair_p, lone_p = np.array(pair_p), np.array(lone_p)
    assert np.all(pair_p < lone_p)
    assert np.median(pair_p) < 0.35 < np.median(lone_p)
