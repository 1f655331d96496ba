"""Spectrum scaling and resolution against closed forms."""

import re

import numpy as np
import pytest
from sigfixtures import FS, recording, time_axis

from pedsense.errors import InputError
from pedsense.signal import Spectrum, spectrum


def test_bin_centred_sinusoid_reads_its_amplitude_and_resolution_is_one_over_T():
    t = time_axis(22.0)
    f0 = 80 / 22.0  # exactly on bin 80
    s = spectrum(recording(0.37 * np.sin(2 * np.pi * f0 * t)))
    assert isinstance(s, Spectrum)
    assert s.resolution_hz == pytest.approx(1 / 22.0)
    k = int(np.argmax(s.amplitude))
    assert s.frequency_hz[k] == pytest.approx(f0)
    assert s.amplitude[k] == pytest.approx(0.37, rel=2e-3)  # symmetric Hann: N/(N-1) gain
    assert s.frequency_hz[-1] == pytest.approx(FS / 2)
    assert s.window == "hann" and s.kind == "amplitude"


def test_zero_padding_interpolates_without_changing_resolution():
    t = time_axis(10.0)
    s = spectrum(np.sin(2 * np.pi * 5.03 * t), FS, zero_pad=8)
    assert s.resolution_hz == pytest.approx(0.1)
    assert s.bin_spacing_hz == pytest.approx(0.1 / 8)


def test_welch_psd_integrates_to_the_variance():
    rng = np.random.default_rng(3)
    x = rng.standard_normal(20000) * 0.2
    s = spectrum(x, FS, kind="psd", segment_s=20.0)
    assert s.kind == "psd" and s.resolution_hz == pytest.approx(0.05)
    var = np.sum(s.amplitude) * s.bin_spacing_hz
    assert var == pytest.approx(0.04, rel=0.05)


@pytest.mark.parametrize("kwargs, says", [
    ({"kind": "nope"}, "kind must be 'amplitude' or 'psd', got 'nope'"),
    ({"zero_pad": 0}, "zero_pad must be a positive integer, got 0"),
    ({"window": "nowindow"}, "unknown window 'nowindow'"),
    ({"detrend": "cubic"}, "detrend must be 'linear', 'constant' or None, got 'cubic'"),
])
def test_bad_arguments_raise_input_error(kwargs, says):
    with pytest.raises(InputError, match=re.escape(says)):
        spectrum(np.zeros(100), FS, **kwargs)


def test_plain_array_needs_a_sample_rate():
    with pytest.raises(InputError, match="sample_rate_hz is required when the signal is a plain array"):
        spectrum(np.zeros(100))
