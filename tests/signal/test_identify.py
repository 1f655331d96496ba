"""identify(): blind and hinted runs on synthetic records; the JSON contract."""

import importlib
import json
import re

import numpy as np
import pytest
from sigfixtures import FS, damped_modes, recording, time_axis

from pedsense.errors import InputError
from pedsense.recordings.recording import Recording
from pedsense.signal import Identification, Peak, identify

MODES = [(3.5712, 0.01, 0.001), (14.318, 0.002, 0.001), (32.23, 0.001, 0.001)]


def _rec(seed=0, noise=2e-4, duration=22.0, **meta):
    t = time_axis(duration)
    x = damped_modes(t, MODES) + noise * np.random.default_rng(seed).standard_normal(t.size)
    return recording(x, **meta)


def test_blind_identification_recovers_three_modes_to_well_below_a_bin():
    ident = identify(_rec())
    assert isinstance(ident, Identification)
    fb = np.array(ident.bridge_frequencies_hz)
    assert list(fb) == sorted(fb)
    assert len(fb) == 3
    for (f, _a, _x), got in zip(MODES, fb, strict=True):
        assert abs(got - f) < 0.1 * ident.resolution_hz
    assert ident.pacing_hz is None
    assert ident.resolution_hz == pytest.approx(1 / 22.0)
    assert all(isinstance(p, Peak) for p in ident.peaks)
    assert all(p.label in {"bridge", "pacing", "hump", "pedestrian", "unknown"} for p in ident.peaks)


def test_json_contract():
    d = identify(_rec()).to_dict()
    json.dumps(d, allow_nan=False)
    assert {"bridge_frequencies_hz", "pacing_hz", "resolution_hz", "peaks"} <= set(d)
    assert all(isinstance(f, float) for f in d["bridge_frequencies_hz"])
    assert d["bridge_frequencies_hz"] == sorted(d["bridge_frequencies_hz"])
    assert d["pacing_hz"] is None and isinstance(d["resolution_hz"], float)
    for p in d["peaks"]:
        assert {"frequency_hz", "amplitude", "snr", "label", "uncertainty_hz"} <= set(p)
        assert all(isinstance(p[k], float) for k in ("frequency_hz", "amplitude", "snr", "uncertainty_hz"))
        assert p["uncertainty_hz"] > 0


def test_hints_from_metadata_give_the_empty_bridge_estimate():
    rec = _rec(activity="standing", pedestrian_mass_kg=60.0, position_m=9.9, span_m=33.0,
               bridge_mass_per_length_kgm=224.0)
    ident = identify(rec)
    assert ident.empty_bridge_frequencies_hz is not None
    e1 = ident.empty_bridge_frequencies_hz[0]
    assert e1 > ident.bridge_frequencies_hz[0]
    assert e1 / ident.bridge_frequencies_hz[0] == pytest.approx(3.5916 / 3.568, rel=1e-3)
    blind = identify(rec, use_metadata=False)
    assert blind.empty_bridge_frequencies_hz is None
    m1 = ident.modes[0]
    assert m1.empty_bridge_uncertainty_hz == pytest.approx(m1.uncertainty_hz * e1 / m1.frequency_hz)


@pytest.mark.parametrize("known", [{}, {"pedestrian_mass_kg": 60.0}, {"position_m": 9.9}])
def test_a_prior_stands_in_for_an_unknown_mass_or_position(known):
    """Span and bridge mass given, the person's mass and/or position not: the estimate is the
    prior's mean correction and its uncertainty holds the prior's spread."""
    exact = identify(_rec(activity="standing", pedestrian_mass_kg=60.0, position_m=9.9,
                          span_m=33.0, bridge_mass_per_length_kgm=224.0))
    ident = identify(_rec(activity="standing", span_m=33.0, bridge_mass_per_length_kgm=224.0,
                          **known))
    m, mx = ident.modes[0], exact.modes[0]
    assert m.frequency_hz == mx.frequency_hz
    assert m.frequency_hz < m.empty_bridge_frequency_hz
    assert m.empty_bridge_uncertainty_hz > 2 * mx.empty_bridge_uncertainty_hz
    assert abs(m.empty_bridge_frequency_hz - mx.empty_bridge_frequency_hz) < (
        2 * m.empty_bridge_uncertainty_hz)
    assert ident.empty_bridge_frequencies_hz[0] == m.empty_bridge_frequency_hz
    note = next(n for n in ident.notes if n.startswith("empty-bridge estimate with a prior"))
    assert ("45-100 kg" in note) == ("pedestrian_mass_kg" not in known)
    assert ("15-50 %" in note) == ("position_m" not in known)
    d = ident.to_dict()
    json.dumps(d, allow_nan=False)
    assert d["modes"][0]["empty_bridge_uncertainty_hz"] == m.empty_bridge_uncertainty_hz
    # without the bridge's mass there is nothing to correct with, and the note says so
    none = identify(_rec(activity="standing", span_m=33.0, **known))
    assert none.empty_bridge_frequencies_hz is None
    # (the library names its parameter, bridge_mass_per_length_kgm=; the CLI its flag)
    assert "no empty-bridge estimate: missing bridge_mass_per_length_kgm=" in none.notes
    with pytest.raises(InputError, match="off the 33"):
        identify(_rec(activity="standing", span_m=33.0, position_m=40.0))


def test_record_with_a_gap_uses_the_longest_segment():
    rec = _rec(duration=30.0)
    t = rec.time_s.copy()
    t[2000:] += 5.0  # a 5 s pause after 20 s
    gapped = Recording(t, rec.acceleration_mps2, FS)
    ident = identify(gapped)
    assert ident.resolution_hz == pytest.approx(1 / 20.0)
    assert any("gap" in n for n in ident.notes)


@pytest.mark.parametrize("kwargs, says", [
    ({"activity": "running"}, "activity must be one of standing, jumping, walking, deck, got 'running'"),
    ({"band_hz": (1.0, 80.0)}, "band 1-80 Hz reaches above the Nyquist frequency 50 Hz"),
    ({"speed_mps": -1.0}, "speed_mps must be between 0.1 and 12 m/s, got -1.0"),
])
def test_bad_hints_raise(kwargs, says):
    with pytest.raises(InputError, match=re.escape(says)):
        identify(_rec(), **kwargs)


def test_not_a_recording():
    with pytest.raises(InputError, match=r"identify\(\) needs a Recording, got ndarray"):
        identify(np.zeros(100))


def test_false_alarm_threshold_grows_with_the_number_of_bins():
    from pedsense.signal import spectrum
    from pedsense.signal.identify import false_alarm_snr_db

    short = spectrum(np.random.default_rng(0).standard_normal(2200), FS)
    long_ = spectrum(np.random.default_rng(0).standard_normal(120_000), 200.0)
    assert false_alarm_snr_db(short, (1.0, 45.0), 12.0) == 12.0  # 968 bins: as calibrated
    # Rayleigh level exceeded once in n bins: sqrt(2 ln n) medians / 1.18; ~53 400 bins
    n = (90.0 - 1.0) * 600.0
    expect = 12.0 + 10 * np.log10(np.log(n) / np.log(2000))
    assert false_alarm_snr_db(long_, (1.0, 90.0), 12.0) == pytest.approx(expect, abs=0.01)


def test_long_walking_record_reports_the_mode_and_no_noise():
    from sigfixtures import walker

    fs, dur = 200.0, 300.0
    t = np.arange(int(fs * dur)) / fs
    x = walker(t, 1.8) + 0.002 * np.sin(2 * np.pi * 4.4 * t)
    x = x + 1e-3 * np.random.default_rng(3).standard_normal(t.size)
    ident = identify(recording(x, fs=fs))
    assert ident.pacing_hz == pytest.approx(1.8, rel=1e-3)
    assert len(ident.bridge_frequencies_hz) == 1
    assert ident.bridge_frequencies_hz[0] == pytest.approx(4.4, rel=1e-4)
    assert any("long record" in n for n in ident.notes)
    assert any("no camel-hump pairing" in n for n in ident.notes)


@pytest.mark.parametrize(("hints", "missing"), [
    ({}, "the speed and span were not given"),
    ({"span_m": 33.0}, "the speed was not given"),
    ({"speed_mps": 1.3}, "the span was not given"),
])
def test_no_pairing_note_names_only_the_hint_that_is_missing(hints, missing):
    """A newcomer gave --span 33 and read "speed/span were not given"."""
    from sigfixtures import walker

    t = time_axis(120.0)
    x = walker(t, 1.8) + 1e-3 * np.random.default_rng(4).standard_normal(t.size)
    ident = identify(recording(x), activity="walking", **hints)
    note = next(n for n in ident.notes if "no camel-hump pairing" in n)
    assert note.endswith(missing), note


def test_exactly_still_ends_are_left_out():
    """A record that reads exactly zero at its start or end (a simulated pedestrian not yet
    or no longer on the span) is analysed without those samples; a short run, or a real
    sensor's noise, is kept."""
    idm = importlib.import_module("pedsense.signal.identify")
    fs = 100.0
    x = np.random.default_rng(3).standard_normal(2000)
    x[:250] = 1e-19 * np.random.default_rng(4).standard_normal(250)  # round-off, not signal
    x[-40:] = 0.0
    rec = Recording(time_s=np.arange(x.size) / fs, acceleration_mps2=x, sample_rate_hz=fs)
    out, lead, trail = idm._without_silent_ends(rec)
    assert (lead, trail) == (2.5, 0.4)
    assert out.n_samples == 2000 - 250 - 40 and out.time_s[0] == 2.5
    short = x.copy()
    short[:250] = np.random.default_rng(5).standard_normal(250)
    short[:5] = 0.0  # fewer than SILENT_MIN_SAMPLES
    short[-40:] = 1e-3  # small but real
    rec2 = Recording(time_s=rec.time_s, acceleration_mps2=short, sample_rate_hz=fs)
    assert idm._without_silent_ends(rec2)[0] is rec2
    zero = Recording(time_s=rec.time_s, acceleration_mps2=np.zeros(2000), sample_rate_hz=fs)
    assert idm._without_silent_ends(zero)[0] is zero


@pytest.mark.parametrize("seed", [2, 3, 9])
def test_a_walker_entering_late_is_analysed_from_entry(seed):
    """`examples/two-pedestrians.toml` on ambient seeds where the walker's whole record gave
    f_b1 1.7-2.6 % above 3.568 Hz, the coupled f_b1 with the 60 kg person standing at 9.9 m
    (GUIDE §4; 3.647, 3.659, 3.628 Hz): its first 1.8 s are exactly zero, and analysed from
    the walker's entry f_b1 lies within 1 % of it (measured 3.595, 3.561, 3.553 Hz), with a
    note that says so."""
    import tomllib
    from pathlib import Path

    from pedsense.simulate import Scenario, simulate

    d = tomllib.loads((Path(__file__).parents[2] / "examples" / "two-pedestrians.toml").read_text())
    d["ambient"]["seed"] = seed
    sim = simulate(Scenario.from_dict(d))
    r = identify(sim.recording(1), activity="walking", use_metadata=False)
    assert abs(r.bridge_frequencies_hz[0] / 3.568 - 1) < 0.01, r.bridge_frequencies_hz
    assert any("exactly still for its first" in n for n in r.notes)


def test_json_band_edge_carries_no_round_off_of_the_sample_rate():
    """A 100 Hz CSV's rate, estimated from its timestamps, is 100.00000000000213 Hz: the default
    band edge (90 % of Nyquist) was serialised as 45.00000000000096."""
    rec = _rec()
    rec = Recording(time_s=rec.time_s, acceleration_mps2=rec.acceleration_mps2,
                    sample_rate_hz=100.00000000000213, metadata={}, provenance={})
    ident = identify(rec)
    assert ident.band_hz[1] != 45.0  # the analysis keeps its own edge
    assert ident.to_dict()["band_hz"] == [1.0, 45.0]
