"""Pacing-line removal: modulated lines regressed out, a weak mode beside them kept and found."""

import numpy as np
import pytest
from sigfixtures import FS, recording, time_axis

from pedsense.errors import InputError
from pedsense.signal import identify
from pedsense.signal.harmonics import remove_lines
from pedsense.signal.spectrum import spectrum

T = 10.7  # a 16 m crossing at 1.5 m/s; 2.5-bin pacing blank = 0.23 Hz
F_MODE = 4.37  # 0.37 Hz (4 bins) above 2 f_p


def _walker_record(seed=0):
    """Lines at 2, 4, 6 Hz modulated by a crossing (sin^2) plus a mode 30 dB below 2 f_p."""
    t = time_axis(T)
    env = np.sin(np.pi * t / T) ** 2
    lines = env * (0.02 * np.sin(2 * np.pi * 2.0 * t + 0.3) + 0.08 * np.sin(2 * np.pi * 4.0 * t + 1.1)
                   + 0.02 * np.sin(2 * np.pi * 6.0 * t + 2.0))
    mode = 2.5e-3 * np.sin(np.pi * t / T) * np.sin(2 * np.pi * F_MODE * t)
    return lines + mode + 1e-5 * np.random.default_rng(seed).standard_normal(t.size)


def _peak(spec, f, half=0.06):
    sel = np.abs(spec.frequency_hz - f) <= half
    return float(spec.amplitude[sel].max())


def test_modulated_lines_removed_and_neighbouring_mode_kept():
    x = _walker_record()
    before, after = spectrum(recording(x)), spectrum(recording(remove_lines(x, FS, [2.0, 4.0, 6.0])))
    for f in (2.0, 4.0, 6.0):
        assert 20 * np.log10(_peak(after, f) / _peak(before, f)) < -60  # measured about -100 dB
    assert _peak(after, F_MODE) == pytest.approx(_peak(before, F_MODE), rel=0.02)


def test_identify_finds_the_mode_beside_a_harmonic_only_with_removal():
    rec = recording(_walker_record())
    with_removal = identify(rec)
    assert with_removal.pacing_hz == pytest.approx(2.0, abs=0.01)
    assert any(abs(f - F_MODE) / F_MODE < 0.005 for f in with_removal.bridge_frequencies_hz)
    assert any("regressed out" in n for n in with_removal.notes)
    # which lines, for the --plot figure and the JSON (not read from the note's wording)
    assert with_removal.regressed_pacing_hz == pytest.approx((2.0, 4.0, 6.0), abs=0.01)
    assert with_removal.to_dict()["regressed_pacing_hz"] == list(with_removal.regressed_pacing_hz)
    # blanking alone: the mode is a bump on the harmonic's Hann skirt and never becomes a peak
    without = identify(rec, remove_pacing_lines=False)
    assert without.regressed_pacing_hz == ()
    assert not any(abs(f - F_MODE) / F_MODE < 0.01 for f in without.bridge_frequencies_hz)
    # the pacing peaks are reported from the original spectrum either way
    pac = [p for p in with_removal.peaks if p.label == "pacing"]
    assert {p.harmonic for p in pac} >= {1, 2, 3}


def test_no_lines_only_removes_the_mean():
    x = 1.0 + np.sin(np.arange(500) / 7.0)
    assert np.allclose(remove_lines(x, FS, []), x - x.mean())


@pytest.mark.parametrize("freqs, match", [
    ([50.0], "Nyquist"), ([0.0], "Nyquist"), ([4.0, 4.1], "closer"),
])
def test_bad_lines(freqs, match):
    with pytest.raises(InputError, match=match):
        remove_lines(np.random.default_rng(0).standard_normal(1000), FS, freqs)


def test_bad_record():
    with pytest.raises(InputError, match="needs a finite 1-D record of at least 8 samples"):
        remove_lines(np.array([1.0, np.nan] * 10), FS, [2.0])
