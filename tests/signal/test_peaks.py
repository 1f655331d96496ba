"""Noise floor, SNR, band handling, and the false-alarm rate on pure noise."""

import numpy as np
import pytest
from sigfixtures import FS, recording, time_axis, walker

from pedsense.errors import InputError
from pedsense.signal import identify, spectrum
from pedsense.signal.peaks import (
    FLOOR_RELATIVE_WINDOW,
    false_alarm_probability,
    find_peaks,
    noise_floor,
    resolve_band,
)


def test_noise_floor_of_white_noise_is_the_rayleigh_median():
    rng = np.random.default_rng(0)
    sigma = 0.01
    x = sigma * rng.standard_normal(6000)
    s = spectrum(x, FS)
    fl = noise_floor(s)
    # one-sided amplitude 2|X|/sum(w): complex noise per bin has E|X|^2 = sigma^2 sum(w^2)
    w = np.hanning(x.size)
    sig_bin = 2 * sigma * np.sqrt(np.sum(w**2) / 2) / np.sum(w)
    expected = sig_bin * np.sqrt(2 * np.log(2))
    mid = (s.frequency_hz > 5) & (s.frequency_hz < 45)
    assert np.median(fl[mid]) == pytest.approx(expected, rel=0.05)


def _damped_mode_spectrum(f0, xi, duration=30.0, peak_over_background=1e4):
    """The expected (noise-free) amplitude spectrum of one damped mode on a flat background:
    sqrt(B + P / (1 + ((f - f0) / g)^2)), g = xi f0, with P / B = ``peak_over_background``."""
    from pedsense.signal.types import Spectrum

    df = 1.0 / duration
    f = np.arange(0.0, FS / 2 + df / 2, df)
    g = xi * f0
    amp = np.sqrt(1.0 + peak_over_background / (1.0 + ((f - f0) / g) ** 2))
    return Spectrum(f, amp, df, df, "amplitude", "hann", FS, int(duration * FS)), g


def test_a_damped_modes_floor_does_not_cap_its_snr():
    """Where a damped mode dominates the floor's window W, the running median is the mode's
    own level W/4 from its centre, so its peak stands 10 log10(1 + (W / (4 g))^2) dB above the
    floor however strong it is. A 2 %-damped mode at 7 Hz under the fixed 2 Hz window: 11.4 dB
    (11.5 with the 61 bins of this 30 s record), below the 12 dB a bridge mode needs; under
    the window widened to half the frequency (3.5 Hz, or down to a 1.25 step narrower):
    14-16 dB."""
    spec, g = _damped_mode_spectrum(7.0, 0.02)
    k = int(np.argmin(np.abs(spec.frequency_hz - 7.0)))
    peak = spec.amplitude[k]

    def snr_db(floor):
        return 20 * np.log10(peak / floor[k])

    def closed_form(w_hz):
        return 10 * np.log10((1 + 1e4) / (1 + 1e4 / (1 + (w_hz / (4 * g)) ** 2)))

    fixed = snr_db(noise_floor(spec, relative_window=0.0))
    assert fixed == pytest.approx(closed_form(2.0), abs=0.3)
    assert fixed < 12.0
    widened = snr_db(noise_floor(spec, relative_window=FLOOR_RELATIVE_WINDOW))
    assert closed_form(3.5 / 1.25) - 0.3 <= widened <= closed_form(3.5) + 0.3
    assert widened > 14.0
    # below 4 Hz half the frequency is under 2 Hz: the floor there is the fixed window's
    low, _ = _damped_mode_spectrum(3.0, 0.02)
    assert np.array_equal(noise_floor(low, relative_window=FLOOR_RELATIVE_WINDOW)[low.frequency_hz < 4.0],
                          noise_floor(low, relative_window=0.0)[low.frequency_hz < 4.0])


def test_the_widened_floor_stays_inside_the_band():
    """Outside the analysis band the spectrum is drift or the anti-alias filter's roll-off:
    the widened window never reaches there, so a roll-off above the band's top (here the
    spectrum 60 dB down above 45 Hz) leaves the floor unchanged below the top's last 1 Hz
    (half the fixed 2 Hz window, which does reach across)."""
    rng = np.random.default_rng(5)
    s = spectrum(rng.standard_normal(3000), FS)
    from dataclasses import replace

    cut = replace(s, amplitude=np.where(s.frequency_hz > 45.0, 1e-3, 1.0) * s.amplitude)
    inside = s.frequency_hz <= 44.0
    assert np.array_equal(noise_floor(s, relative_window=FLOOR_RELATIVE_WINDOW)[inside],
                          noise_floor(cut, relative_window=FLOOR_RELATIVE_WINDOW)[inside])
    # without the band limit a 0.5 f window at 40 Hz (30-50 Hz) would take in the roll-off
    assert np.median(noise_floor(cut, band_hz=(1.0, 50.0), relative_window=FLOOR_RELATIVE_WINDOW)
                     [(s.frequency_hz > 40) & inside]) < \
        0.9 * np.median(noise_floor(s, relative_window=FLOOR_RELATIVE_WINDOW)[(s.frequency_hz > 40) & inside])


def test_sinusoid_snr_matches_amplitude_over_floor():
    t = time_axis(22.0)
    rng = np.random.default_rng(2)
    x = 0.1 * np.sin(2 * np.pi * 6.31 * t) + 0.01 * rng.standard_normal(t.size)
    s = spectrum(x, FS)
    fl = noise_floor(s)
    pk = [p for p in find_peaks(s, floor=fl) if abs(p.frequency_hz - 6.31) < 0.05]
    assert len(pk) == 1
    k = int(np.argmin(np.abs(s.frequency_hz - 6.31)))
    assert pk[0].snr == pytest.approx(pk[0].amplitude / fl[k], rel=1e-6)
    assert pk[0].snr_db > 30
    assert pk[0].amplitude == pytest.approx(0.1, rel=0.03)


@pytest.mark.parametrize(("threshold_db", "max_rate"), [(12.0, 0.35), (14.0, 0.05)])
def test_pure_noise_false_alarm_rate(threshold_db, max_rate):
    """False 'bridge' peaks per 22 s white-noise record (measured over 200 seeds: 0.20 at
    12 dB, 0.045 at 13 dB, 0.01 at 14 dB); 40 seeds here."""
    t = time_axis(22.0)
    n_false = 0
    for seed in range(40):
        x = np.random.default_rng(seed).standard_normal(t.size)
        n_false += len(identify(recording(x), min_bridge_snr_db=threshold_db).bridge_frequencies_hz)
    assert n_false / 40 <= max_rate


def test_band_defaults_and_errors():
    s = spectrum(np.random.default_rng(0).standard_normal(2200), FS)
    assert resolve_band(s, (1.0, None)) == (1.0, pytest.approx(45.0))
    with pytest.raises(InputError, match="Nyquist"):
        resolve_band(s, (1.0, 60.0))
    with pytest.raises(InputError, match="band lower edge -1 Hz is negative"):
        resolve_band(s, (-1.0, 10.0))
    with pytest.raises(InputError, match="band 10-10.01 Hz is empty or narrower than three bins"):
        resolve_band(s, (10.0, 10.01))


def test_peaks_outside_the_band_are_not_listed():
    t = time_axis(22.0)
    x = np.sin(2 * np.pi * 0.6 * t) + np.sin(2 * np.pi * 8.0 * t) + np.sin(2 * np.pi * 30 * t)
    x += 1e-3 * np.random.default_rng(0).standard_normal(t.size)
    s = spectrum(x, FS)
    fs_ = [p.frequency_hz for p in find_peaks(s, band_hz=(1.0, 20.0), min_snr_db=20)]
    assert any(abs(f - 8.0) < 0.01 for f in fs_)
    assert not any(f < 1.0 or f > 20.0 for f in fs_)


def test_noise_floor_leaves_ignored_bins_out():
    """Bins emptied by a line regression must not pull the running median down."""
    dragged, kept = [], []
    for seed in range(20):
        x = np.random.default_rng(seed).standard_normal(1000)  # 10 s: 31 bins span 3 Hz
        s = spectrum(x, FS)
        plain = noise_floor(s)
        emptied = np.zeros(s.frequency_hz.size, bool)
        for f_line in (2.3, 4.6):  # +-2 bins around two lines, as remove_lines leaves them
            emptied |= np.abs(s.frequency_hz - f_line) <= 0.25
        holed = type(s)(**{**s.__dict__, "amplitude": np.where(emptied, 1e-3 * s.amplitude, s.amplitude)})
        near = (s.frequency_hz > 1.0) & (s.frequency_hz < 6.0)
        dragged.append(np.median(noise_floor(holed)[near] / plain[near]))
        kept.append(np.median(noise_floor(holed, ignore=emptied)[near] / plain[near]))
        # an all-False mask changes nothing
        assert np.array_equal(noise_floor(s, ignore=np.zeros_like(emptied)), plain)
    assert np.median(dragged) < 10 ** (-1.5 / 20)  # the hollow bins drag the median ~2 dB down
    assert np.median(kept) == pytest.approx(1.0, abs=0.05)


def test_walker_comb_in_short_noisy_records_raises_few_false_modes():
    """Three strong pacing lines over white noise, 6-8 s (a fast crossing of a short span).

    Regressing the lines out empties +-2 bins around each; before the residual's floor
    left them out, its median sat up to 8 dB low beside the lines and 37 of 120 such
    records reported a noise peak as a "bridge" mode (mostly at 1-2 Hz, below f_p);
    with them left out, 12 of 120.
    """
    n_false = 0
    for duration in (6.0, 8.0):
        t = time_axis(duration)
        env = np.sin(np.pi * t / duration) ** 2  # the crossing's mode-shape modulation
        comb = env * walker(t, 2.3, amps=(1.0, 0.8, 0.6))
        for seed in range(60):
            x = comb + 0.01 * np.random.default_rng(seed).standard_normal(t.size)
            n_false += bool(identify(recording(x)).bridge_frequencies_hz)
    assert n_false <= 20


@pytest.mark.parametrize("duration", [5.0, 22.0])
def test_noise_p_value_is_calibrated_on_white_noise(duration):
    """The noise p-value of a reported mode says how often noise alone reports one like it.

    The share of white-noise records with a false mode must agree with the predicted
    probability at the 12 dB threshold, and a p-value below 0.05 must be about as rare as
    it says, in a short record (whose running median scatters most) and a long one.
    Measured (200 seeds): 5 s 0.100 with a mode (predicted 0.105), 5.5 % with p < 0.05;
    22 s 0.055 (0.081), 3.5 %. With the fixed 2 Hz floor window before step 2's widening
    (600 / 200 seeds): 5 s 0.108 (0.122), 4.5 %; 22 s 0.150 (0.148), 4.5 %: the wider median
    scatters less, so fewer noise peaks pass 12 dB in the longer record.
    """
    t = time_axis(duration)
    n_bins = (45.0 - 1.0) * duration
    expected = false_alarm_probability(12.0, n_bins, duration, widened=True)  # blind, no comb
    assert 0.05 < expected < 0.2
    with_mode, small_p = 0, 0
    seeds = 200
    for seed in range(seeds):
        # a phone's own noise level (0.01 m/s^2): broadband motion of 1 m/s^2 would be a
        # walker's gait (identify.GAIT_MOTION_BESIDE_LINE_RMS_MPS2), judged by the gait's p-value
        x = 0.01 * np.random.default_rng(1000 + seed).standard_normal(t.size)
        modes = identify(recording(x)).modes
        with_mode += bool(modes)
        small_p += any(m.noise_p_value < 0.05 for m in modes)
        assert all(0.0 < m.noise_p_value <= expected + 1e-9 for m in modes)
    assert 0.5 * expected <= with_mode / seeds <= 1.6 * expected
    assert small_p / seeds <= 0.09


def test_strong_mode_has_a_tiny_noise_p_value():
    t = time_axis(22.0)
    x = 0.1 * np.sin(2 * np.pi * 6.31 * t) + 0.01 * np.random.default_rng(2).standard_normal(t.size)
    ident = identify(recording(x))
    tone = [m for m in ident.modes if abs(m.frequency_hz - 6.31) < 0.01]
    assert len(tone) == 1 and tone[0].noise_p_value < 1e-6
    # this seed's noise also puts a 13 dB peak near 20 Hz: p ~ 0.05, as weak as it is
    others = [m.noise_p_value for m in ident.modes if m is not tone[0]]
    assert all(p > 0.01 for p in others)
    assert ident.to_dict()["modes"][0]["noise_p_value"] == ident.modes[0].noise_p_value
    assert false_alarm_probability(float("inf"), 1000, 22.0) == 0.0
    assert false_alarm_probability(12.0, 0, 22.0) == 0.0
    assert false_alarm_probability(float("nan"), 1000, 22.0) == 1.0
    # a short record's noise makes strong peaks more often than a long one's
    assert false_alarm_probability(14.0, 1000, 5.0) > 3 * false_alarm_probability(14.0, 1000, 60.0)


def test_noise_floor_rejects_a_mask_that_is_not_one_bool_per_bin():
    s = spectrum(np.random.default_rng(0).standard_normal(1000), FS)
    with pytest.raises(InputError, match="boolean mask"):
        noise_floor(s, ignore=np.array([3, 4, 5]))
    with pytest.raises(InputError, match="boolean mask"):
        noise_floor(s, ignore=np.zeros(10, bool))
