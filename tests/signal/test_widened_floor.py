"""Which records identify() judges on the widened noise floor (step 2), and what follows from it:
the floor it returns, the p-value table its modes take, and the widening's own edge cases."""

from __future__ import annotations

import numpy as np
import pytest
from sigfixtures import recording, time_axis, walker

from pedsense.signal import identify, spectrum
from pedsense.signal.identify import band_bins
from pedsense.signal.peaks import (
    FLOOR_RELATIVE_WINDOW,
    false_alarm_probability,
    noise_floor,
    resolve_band,
    widened_share,
)


def _ambient_mode(duration=30.0, fs=100.0, f0=6.5, xi=0.015, seed=3, noise=0.2):
    """A randomly excited damped mode (white force through a single-mode filter) plus noise."""
    from scipy.signal import lfilter

    rng = np.random.default_rng(seed)
    n = int(duration * fs)
    w0, dt = 2 * np.pi * f0, 1 / fs
    r = np.exp(-xi * w0 * dt)
    x = lfilter([1.0], [1.0, -2 * r * np.cos(w0 * dt * np.sqrt(1 - xi**2)), r * r],
                rng.standard_normal(n))
    return x / np.std(x) + noise * rng.standard_normal(n)


def _floors(rec):
    spec = spectrum(rec)
    band = resolve_band(spec, None)
    return (spec, noise_floor(spec, band_hz=band),
            noise_floor(spec, band_hz=band, relative_window=FLOOR_RELATIVE_WINDOW))


@pytest.mark.parametrize("activity", ["standing", "jumping", "deck"])
def test_a_declared_fixed_sensor_is_judged_on_the_widened_floor(activity):
    rec = recording(_ambient_mode())
    spec, narrow, wide = _floors(rec)
    ident = identify(rec, activity=activity)
    assert not np.array_equal(narrow, wide)
    assert np.array_equal(ident.noise_floor, wide)


def test_a_blind_record_without_a_comb_or_a_speed_is_a_fixed_sensors():
    rec = recording(_ambient_mode())
    _, narrow, wide = _floors(rec)
    ident = identify(rec, use_metadata=False)
    assert ident.pacing_hz is None
    assert np.array_equal(ident.noise_floor, wide)
    # with a speed the record is a moving sensor's (step 6 pairs its humps): the 2 Hz floor
    moving = identify(rec, use_metadata=False, speed_mps=1.3, span_m=30.0)
    assert moving.pacing_hz is None
    assert np.array_equal(moving.noise_floor, narrow)


def test_a_walkers_record_keeps_the_2_hz_floor():
    t = time_axis(30.0)
    x = walker(t, 1.9) + 0.05 * _ambient_mode()
    rec = recording(x)
    _, narrow, wide = _floors(rec)
    declared = identify(rec, activity="walking", remove_pacing_lines=False)
    assert np.array_equal(declared.noise_floor, narrow)
    blind = identify(rec, use_metadata=False, remove_pacing_lines=False)
    assert blind.pacing_hz == pytest.approx(1.9, abs=0.02)   # the comb makes it a walker's
    assert np.array_equal(blind.noise_floor, narrow)


def test_a_fixed_sensors_p_value_takes_the_table_of_its_floor():
    """The widened floor's white-noise table holds where the floor widens over most of the
    band (100 Hz sampling, the default band); at 20 Hz it widens over a third of the band's
    bins, so the p-value takes the 2 Hz floor's table."""
    for fs, widened_table in ((100.0, True), (20.0, False)):
        rec = recording(_ambient_mode(fs=fs, f0=3.7), fs=fs)
        ident = identify(rec, activity="standing")
        spec = spectrum(rec)
        band = resolve_band(spec, None)
        (mode,) = [m for m in ident.modes if abs(m.frequency_hz - 3.7) < 0.1]
        snr_db = 20 * np.log10(mode.snr)
        args = (snr_db, band_bins(spec, band), rec.duration_s)
        assert mode.noise_p_value == pytest.approx(
            false_alarm_probability(*args, widened=widened_table), rel=1e-9)
        assert mode.noise_p_value != pytest.approx(
            false_alarm_probability(*args, widened=not widened_table), rel=1e-3)
    assert widened_share(spectrum(rec), None) < 0.4


def test_a_one_bin_window_still_widens_and_ends():
    """From a 1-bin base window the widening's rungs grow by 2 bins at least (x1.25 rounds
    1 back to 1, which looped for ever)."""
    s = spectrum(np.random.default_rng(0).standard_normal(3000), 100.0)
    fl = noise_floor(s, window_hz=0.01, min_bins=1, relative_window=FLOOR_RELATIVE_WINDOW)
    assert fl.shape == s.amplitude.shape and np.all(np.isfinite(fl))


def test_with_bins_left_out_the_widened_window_stays_inside_the_band():
    """Bins left out of the median (``ignore``: step 5b's emptied lines) stretch a window of
    n kept bins over more than n bins' width: its reach is read from the kept bins' own
    frequencies, so a roll-off above the band's top still never enters the floor below it."""
    from dataclasses import replace

    rng = np.random.default_rng(5)
    s = spectrum(rng.standard_normal(3000), 100.0)
    f = s.frequency_hz
    ignore = np.zeros(f.size, bool)
    for line in np.arange(2.0, 44.5, 1.9):       # 23 lines, +-2.5 bins each emptied
        ignore |= np.abs(f - line) <= 2.5 * s.resolution_hz
    cut = replace(s, amplitude=np.where(f > 45.0, 1e-3, 1.0) * s.amplitude)
    inside = f <= 43.0   # the 2 Hz window itself may reach across within its own half-width
    a = noise_floor(s, ignore=ignore, relative_window=FLOOR_RELATIVE_WINDOW)
    b = noise_floor(cut, ignore=ignore, relative_window=FLOOR_RELATIVE_WINDOW)
    assert np.array_equal(a[inside], b[inside])
