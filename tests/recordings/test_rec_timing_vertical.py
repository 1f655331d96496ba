"""Timing checks and vertical extraction, as pure functions."""

from __future__ import annotations

import numpy as np
import pytest
from recfixtures import G, walk

from pedsense.errors import RecordingError
from pedsense.recordings.timing import regularise
from pedsense.recordings.vertical import (
    project_on_gravity,
    up_vectors_from_quaternions,
    vertical_from_column,
    vertical_from_lowpass,
    vertical_from_quaternions,
)


def _sine(t):
    return np.sin(2 * np.pi * 1.7 * t + 0.3)


def test_uniform_clock_is_kept_as_is():
    t = 12.5 + np.arange(1000) / 200.0
    r = regularise(t, _sine(t), "x.csv")
    assert r.timing["resampled"] is False
    np.testing.assert_array_equal(r.time_s, t)
    assert r.sample_rate_hz == pytest.approx(200.0)
    assert r.timing["raw_sample_rate_hz"] == pytest.approx(200.0)
    assert r.timing["nyquist_hz"] == pytest.approx(100.0)


def test_leading_zero_rows_and_negative_times_dropped():
    t = np.arange(-5, 995) / 100.0
    v = np.column_stack([_sine(t), np.cos(t), 9.8 + 0 * t])
    v[:8] = 0.0  # warm-up rows (5 negative-time rows among them)
    r = regularise(t, v, "x.csv")
    assert r.timing["dropped_leading_zero_rows"] == 8
    assert r.timing["dropped_negative_time_rows"] == 0  # already gone with the zeros
    v[:8] = 1.0
    r = regularise(t, v, "x.csv")
    assert r.timing["dropped_negative_time_rows"] == 5
    assert r.time_s[0] == 0.0


def test_gaps_split_segments_and_short_fragments_are_dropped():
    t = np.concatenate([np.arange(3) * 0.02, 1 + np.arange(500) * 0.01, 8 + np.arange(400) * 0.01])
    r = regularise(t, _sine(t), "x.csv")
    assert r.timing["dropped_fragment_samples"] == 3
    assert r.timing["segments"] == 2
    assert r.timing["gaps"][0]["start_s"] == pytest.approx(1 + 499 * 0.01)
    assert r.timing["gaps"][0]["duration_s"] == pytest.approx(8 - (1 + 499 * 0.01))


def test_jittery_clock_is_resampled_at_raw_rate():
    rng = np.random.default_rng(3)
    steps = 0.005 * (1 + 0.3 * rng.uniform(-1, 1, 4000))
    t = np.concatenate([[0], np.cumsum(steps)])
    r = regularise(t, _sine(t), "x.csv")
    assert r.timing["resampled"] is True
    assert r.timing["jitter_rms"] > 0.1
    assert r.sample_rate_hz == pytest.approx(t.size / (t[-1] - t[0]), rel=1e-3)
    np.testing.assert_allclose(np.diff(r.time_s), 1 / r.sample_rate_hz, rtol=1e-9)
    np.testing.assert_allclose(r.values[:, 0], _sine(r.time_s), atol=2e-3)


def test_a_few_out_of_order_and_repeated_samples_are_repaired():
    t = np.arange(2000) / 100.0
    v = _sine(t)
    t2, v2 = t.copy(), v.copy()
    t2[[500, 501]] = t2[[501, 500]]
    v2[[500, 501]] = v2[[501, 500]]
    t2 = np.insert(t2, 900, t2[900])
    v2 = np.insert(v2, 900, v2[900])
    r = regularise(t2, v2, "x.csv")
    assert r.timing["reordered_samples"] == 1
    assert r.timing["duplicate_time_stamps"] == 1
    np.testing.assert_allclose(r.values[:, 0], v)


def test_truncated_last_row_dropped_but_inner_nan_refused():
    t = np.arange(500) / 100.0
    v = _sine(t)
    v[-1] = np.nan
    assert regularise(t, v, "x.csv").timing["dropped_incomplete_rows"] == 1
    v[100] = np.nan
    with pytest.raises(RecordingError, match=r"x\.csv: 1 row\(s\) with missing"):
        regularise(t, v, "x.csv")


def test_rate_change_between_segments_resamples_to_dominant_rate():
    t = np.concatenate([np.arange(400) / 100.0, 5.0 + np.arange(1200) / 120.0])
    r = regularise(t, _sine(t), "x.csv")
    assert r.sample_rate_hz == pytest.approx(120.0)
    assert r.timing["resampled"] is True
    assert r.timing["segment_rates_hz"] == pytest.approx([100.0, 120.0])
    assert r.timing["segments"] == 2
    np.testing.assert_allclose(r.values[:, 0], _sine(r.time_s), atol=2e-2)


def test_slow_start_up_stretch_is_dropped_as_fragments():
    """Like the Pixel file: a few 50 Hz samples before the 405 Hz stream starts."""
    t = np.concatenate([np.arange(6) / 50.0, 0.2 + np.arange(2000) / 400.0])
    r = regularise(t, _sine(t), "x.csv")
    assert r.timing["dropped_fragment_samples"] == 6
    assert r.timing["segments"] == 1
    assert r.sample_rate_hz == pytest.approx(400.0, rel=1e-3)


def test_clock_destroyed_is_refused_with_explanation():
    t = np.round(np.arange(1000) / 100.0, 1)
    with pytest.raises(RecordingError, match="spreadsheet"):
        regularise(t, _sine(t), "x.csv")


def test_gravity_projection_is_exact():
    w = walk(duration_s=5, sway_rad=0.4)
    np.testing.assert_allclose(
        project_on_gravity(w.total_mps2, w.gravity_mps2), w.vertical_mps2, atol=1e-9
    )


def test_quaternion_up_vector_and_convention_choice():
    w = walk(duration_s=5, sway_rad=0.4)
    up = up_vectors_from_quaternions(w.quat_xyzw)
    np.testing.assert_allclose(up * G, w.gravity_mps2, atol=1e-9)
    conj = w.quat_xyzw * np.array([-1, -1, -1, 1])  # the other convention's quaternion
    r = vertical_from_quaternions(w.total_mps2, conj)
    assert r is not None
    e = r.acceleration_mps2 - w.vertical_mps2
    assert np.sqrt(np.mean(e**2)) < 0.02


def test_quaternion_that_does_not_fit_is_rejected():
    w = walk(duration_s=5)
    rng = np.random.default_rng(0)
    q = rng.standard_normal((w.time_s.size, 4))
    assert vertical_from_quaternions(w.total_mps2, q) is None


def test_lowpass_is_biased_when_the_phone_rocks_at_the_pacing_rate():
    """Why the method is flagged approximate: rocking leaks horizontal motion into 'vertical'."""
    still = walk(duration_s=30, sway_rad=0.0)
    rock = walk(duration_s=30, sway_rad=0.35)
    e_still = vertical_from_lowpass(still.total_mps2, 100.0).acceleration_mps2 - still.vertical_mps2
    e_rock = vertical_from_lowpass(rock.total_mps2, 100.0).acceleration_mps2 - rock.vertical_mps2
    rms = lambda x: float(np.sqrt(np.mean(x**2)))  # noqa: E731
    assert rms(e_still[500:-500]) < 0.02
    assert rms(e_rock[500:-500]) > 5 * rms(e_still[500:-500])


@pytest.mark.parametrize("sign", [1.0, -1.0])
def test_single_column_with_gravity_is_upward_positive(sign):
    w = walk(duration_s=10)
    col = sign * (G + w.vertical_mps2)  # an inverted axis (iOS-like) reads -g
    r = vertical_from_column(col, 100.0)
    np.testing.assert_allclose(
        r.acceleration_mps2, w.vertical_mps2 - w.vertical_mps2.mean(), atol=1e-9
    )
