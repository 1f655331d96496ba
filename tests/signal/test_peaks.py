"""Noise floor, SNR, band handling, and the false-alarm rate on pure noise."""

import numpy as np
import pytest
from sigfixtures import FS, recording, time_axis

from pedsense.errors import InputError
from pedsense.signal import identify, spectrum
from pedsense.signal.peaks import find_peaks, noise_floor, resolve_band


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
    with pytest.raises(InputError):
        resolve_band(s, (-1.0, 10.0))
    with pytest.raises(InputError):
        resolve_band(s, (10.0, 10.01))


def test_peaks_outside_the_band_are_not_listed():
    t = time_axis(22.0)
    x = np.sin(2 * np.pi * 0.6 * t) + np.sin(2 * np.pi * 8.0 * t) + np.sin(2 * np.pi * 30 * t)
    x += 1e-3 * np.random.default_rng(0).standard_normal(t.size)
    s = spectrum(x, FS)
    fs_ = [p.frequency_hz for p in find_peaks(s, band_hz=(1.0, 20.0), min_snr_db=20)]
    assert any(abs(f - 8.0) < 0.01 for f in fs_)
    assert not any(f < 1.0 or f > 20.0 for f in fs_)
