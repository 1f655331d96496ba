"""Windows, baseline and change flags on synthetic time-stamped peaks."""

from __future__ import annotations

from datetime import UTC, datetime, timedelta

import numpy as np
import pytest

from pedsense.crowd import CrowdPeaks
from pedsense.crowd.tracking import parse_scheme, time_windows, track
from pedsense.errors import InputError

T0 = datetime(2026, 2, 2, tzinfo=UTC)  # Monday


def timed_peaks(n_weeks: int, per_week: int, f1_by_week, seed=0, scatter=0.007) -> CrowdPeaks:
    """Walkers' recordings (a pacing peak each: symmetric errors, no added-mass shift)."""
    rng = np.random.default_rng(seed)
    rid, f, snr, unc, lab, st = [], [], [], [], [], []
    r = 0
    for w in range(n_weeks):
        for k in range(per_week):
            t = T0 + timedelta(days=7 * w) + k * timedelta(days=7) / per_week
            for m in (f1_by_week(w), 14.37):
                if rng.random() < 0.8:
                    rid.append(r)
                    f.append(m * (1 + scatter * rng.standard_normal()))
                    snr.append(20.0)
                    unc.append(0.003 * m)
                    lab.append("mode")
                    st.append(np.datetime64(t.replace(tzinfo=None), "us"))
            rid.append(r)
            f.append(rng.uniform(1.6, 2.4))
            snr.append(40.0)
            unc.append(0.01)
            lab.append("pacing")
            st.append(np.datetime64(t.replace(tzinfo=None), "us"))
            r += 1
    return CrowdPeaks(np.array(rid), np.array(f), np.array(snr), np.array(unc), np.array(lab),
                      np.arange(r), np.array(st, dtype="datetime64[us]"))


def test_windows_and_schemes():
    assert parse_scheme("day")[1] == timedelta(days=1)
    assert parse_scheme("week")[1] == timedelta(days=7)
    assert parse_scheme("3")[1] == timedelta(days=3)
    with pytest.raises(InputError, match="window must be 'day', 'week' or a number of days"):
        parse_scheme("fortnight")
    with pytest.raises(InputError, match="window length must be a positive number of days"):
        parse_scheme("-1")
    w = time_windows(datetime(2026, 2, 4, 15, tzinfo=UTC), datetime(2026, 2, 17, tzinfo=UTC), "week")
    assert w[0].start == datetime(2026, 2, 2, tzinfo=UTC)  # Monday
    assert len(w) == 3 and all(b.start == a.end for a, b in zip(w, w[1:], strict=False))
    d = time_windows(datetime(2026, 2, 4, 15, tzinfo=UTC), datetime(2026, 2, 5, 1, tzinfo=UTC), "day")
    assert [x.start.day for x in d] == [4, 5]


def test_no_flag_on_an_unchanged_bridge():
    pk = timed_peaks(8, 30, lambda w: 3.59, seed=1)
    tr = track(pk, scheme="week", baseline=4)
    assert len(tr.windows) == 8
    assert sum(w.in_baseline for w in tr.windows) == 4
    assert tr.flags == ()
    assert abs(tr.baseline.modes[0].frequency_hz / 3.59 - 1) < 0.003
    for w in tr.windows:
        c = w.comparisons[0]
        assert c.band_hz[0] < c.baseline_hz < c.band_hz[1]


def test_flags_a_one_percent_drop_with_evidence():
    pk = timed_peaks(8, 30, lambda w: 3.59 if w < 5 else 3.59 * 0.99, seed=2)
    tr = track(pk, scheme="week", baseline=4, k_sigma=3.0, threshold_pct=0.5)
    flagged_weeks = sorted({(f.window.start - T0).days // 7 for f in tr.flags})
    assert flagged_weeks == [5, 6, 7]
    f = tr.flags[0]
    assert f.mode_index == 0 and f.shift_pct < -0.5
    assert f.frequency_hz < f.band_hz[0]
    assert len(f.recording_ids) == f.support > 10
    # the evidence are recordings of that window
    assert all(150 <= i < 180 for i in f.recording_ids)
    assert "off its baseline" in f.message
    d = tr.to_dict()
    assert d["flags"][0]["recording_ids"] == list(f.recording_ids)


def test_user_threshold_suppresses_small_but_significant_shifts():
    pk = timed_peaks(8, 60, lambda w: 3.59 if w < 5 else 3.59 * 0.996, seed=3, scatter=0.003)
    strict = track(pk, baseline=4, k_sigma=3.0, threshold_pct=0.0)
    lenient = track(pk, baseline=4, k_sigma=3.0, threshold_pct=1.0)
    assert strict.flags and not lenient.flags


def test_explicit_baseline_period():
    pk = timed_peaks(6, 20, lambda w: 3.59, seed=4)
    tr = track(pk, scheme="day", baseline=(T0, T0 + timedelta(days=14)))
    assert tr.scheme == "day"
    assert tr.baseline_window.end == T0 + timedelta(days=14)
    with pytest.raises(InputError, match="baseline end must be after its start"):
        track(pk, baseline=(T0 + timedelta(days=3), T0))


def test_flags_a_five_percent_drop_which_was_reported_missing():
    """A 10 % loss of the whole span's stiffness (f1 -5 %, here -6 %) matched no baseline mode within the
    old 5 % and was reported 'missing', never flagged: the bigger the damage, the less alarm."""
    pk = timed_peaks(6, 20, lambda w: 3.59 if w < 4 else 3.59 * 0.94, seed=5)
    tr = track(pk, scheme="week", baseline=4)
    flagged_weeks = sorted({(f.window.start - T0).days // 7 for f in tr.flags if f.mode_index == 0})
    assert flagged_weeks == [4, 5]
    assert all(f.shift_pct == pytest.approx(-6.0, abs=0.5) for f in tr.flags)
    old = track(pk, scheme="week", baseline=4, match_rel=0.05)
    assert old.flags == ()
    assert {c.status for w in old.windows[4:] for c in w.comparisons[:1]} == {"not found"}


def test_a_mode_is_compared_with_its_own_baseline_mode_only():
    """A window mode 19 % above f1 is nearer to f1 than to f2 = 4 f1: matched to mode 1; the
    window's f2 is matched to mode 2, not stolen by mode 1's wide match."""
    pk = timed_peaks(6, 20, lambda w: 3.59 if w < 4 else 3.59 * 1.19, seed=6)
    tr = track(pk, scheme="week", baseline=4)
    last = tr.windows[-1].comparisons
    assert last[0].status == "compared" and last[0].frequency_hz == pytest.approx(4.27, rel=0.01)
    assert last[1].status == "compared" and last[1].frequency_hz == pytest.approx(14.37, rel=0.01)
    assert [f.mode_index for f in tr.flags] == [0, 0]


def test_windows_with_too_few_recordings_say_so():
    pk = timed_peaks(6, 4, lambda w: 3.59, seed=7)  # four recordings a week
    tr = track(pk, scheme="week", baseline=4)
    statuses = {c.status for w in tr.windows for c in w.comparisons}
    assert statuses == {"too few recordings"}
    d = tr.to_dict()["windows"][0]["comparisons"][0]
    assert d["status"] == "too few recordings" and d["missing"] is True
    assert {c.status for w in track(pk, scheme="week", baseline=4, min_window_recordings=4).windows
            for c in w.comparisons} == {"compared"}
