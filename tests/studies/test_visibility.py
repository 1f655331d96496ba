"""The 'visible' measure of the figure studies (peak over local floor) on closed-form signals."""

from __future__ import annotations

import numpy as np

from pedsense.studies.common import peak_snr_db
from pedsense.studies.methods import hann_spectrum

FS, T = 100.0, 22.0


def _ringdown(f_hz: float, xi: float, start_s: float = 11.0) -> np.ndarray:
    """Free decay of one mode (frequency f, damping ratio xi) starting mid-record: its
    spectrum is the mode's resonance curve, half-power half-width xi f, and nothing else."""
    t = np.arange(int(FS * T)) / FS
    s = np.clip(t - start_s, 0.0, None)
    w = 2 * np.pi * f_hz
    return np.where(t >= start_s, np.exp(-xi * w * s) * np.sin(w * np.sqrt(1 - xi**2) * s), 0.0)


def test_a_broad_noise_free_mode_is_visible_when_its_damping_is_given():
    # mode 3 of the paper's bridge under Rayleigh xi = 1 % (fitted on modes 1-2): xi_3 = 1.89 %,
    # half-power half-width 0.61 Hz, wider than the bin-based floor's exclusion (0.18 Hz)
    spec = hann_spectrum(_ringdown(32.34, 0.0189), FS)
    own_skirt = peak_snr_db(spec, 32.34)  # floor 0.18-1.5 Hz away: inside the bump itself
    banded = peak_snr_db(spec, 32.34, damping_ratio=0.0189)
    assert own_skirt < 7.0          # the mode alone, without any background, reads as 'absent'
    assert 11.0 < banded < 16.0      # an isolated Lorentzian: about 13.5 dB by the banded measure


def test_a_narrow_mode_keeps_the_bin_based_measure():
    # xi f below two bins (0.09 Hz): the damping argument changes nothing
    x = _ringdown(3.57, 0.0016, start_s=0.0) + 1e-4 * np.random.default_rng(0).standard_normal(2200)
    spec = hann_spectrum(x, FS)
    assert peak_snr_db(spec, 3.57, damping_ratio=0.0016) == peak_snr_db(spec, 3.57)
    assert np.isnan(peak_snr_db(spec, 51.7, damping_ratio=0.02))  # beyond Nyquist


def test_paper_scenario_can_switch_the_ambient_force_off():
    from pedsense.studies.scenarios import paper_scenario_dict

    assert paper_scenario_dict("walking")["ambient"]["force_std_N"] == 1.0  # the paper's N(0, 1)
    assert paper_scenario_dict("walking", ambient_std_N=0.0)["ambient"]["force_std_N"] == 0.0
