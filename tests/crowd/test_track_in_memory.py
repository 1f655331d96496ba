"""Tracking a bridge from in-memory identifications (``CrowdPeaks.from_identifications(...,
start_times=...)``) gives what the same recordings give from a SQLite store."""

from __future__ import annotations

from datetime import UTC, datetime, timedelta, timezone

import numpy as np
import pytest

from pedsense.crowd import CROWD_IDENTIFY_OPTIONS, CrowdPeaks, peak_records
from pedsense.crowd.synthetic import simulate_crowd
from pedsense.crowd.tracking import track
from pedsense.errors import InputError
from pedsense.recordings import phyphox_with_g_text
from pedsense.signal import Identification, identify
from pedsense.store import IngestItem, PeakRow, RecordingInfo, Store

from .conftest import BRIDGE

#: Elements 4 and 5 (midspan) lose 20 % of EI: f_b1 3.592 -> 3.430 Hz (docs/python-api.md, 6).
DAMAGED = {**BRIDGE, "element_stiffness_factors": [1, 1, 1, 1, 0.8, 0.8, 1, 1, 1, 1]}
T0 = datetime(2026, 3, 2, 7, 0, tzinfo=UTC)  # a Monday
PER_WEEK = 8
SETTINGS = {"scheme": "week", "baseline": 3, "min_window_recordings": 4}


@pytest.fixture(scope="module")
def crowd():
    """Four weeks of eight 12 s crossings, the fourth on the damaged bridge, identified blind
    with the crowd's options; one more recording in week 2 whose identification found no peak.

    Returns (identifications, recordings or None, activities, start times)."""
    pairs = (simulate_crowd(BRIDGE, 3 * PER_WEEK, 21, duration_s=12.0)
             + simulate_crowd(DAMAGED, PER_WEEK, 22, duration_s=12.0))
    idents: list[Identification] = [identify(r, use_metadata=False, **CROWD_IDENTIFY_OPTIONS)
                                    for _, r in pairs]
    recs = [r for _, r in pairs]
    acts: list[str | None] = [d["pedestrians"][0]["activity"] for d, _ in pairs]
    starts = [T0 + timedelta(days=7 * (i // PER_WEEK)) + (i % PER_WEEK) * timedelta(hours=19)
              for i in range(len(pairs))]
    # a crossing with no usable peak still counts in its window (8 + 1 recordings in week 2)
    idents.append(Identification(bridge_frequencies_hz=(), pacing_hz=None, resolution_hz=1 / 12,
                                 peaks=()))
    recs.append(None)
    acts.append(None)
    starts.append(T0 + timedelta(days=8, hours=3))
    return idents, recs, acts, starts


def _stored_tracking(tmp_path, idents, recs, acts, starts):
    """Ingest the recordings into a fresh SQLite store; track from its peaks frame.
    Returns (tracking, the store's recording ids in input order)."""
    with Store(f"sqlite:///{tmp_path / 'monitor.db'}", raw_dir=tmp_path / "raw",
               durable=False) as store:
        store.add_bridge("B", span_m=33.0)
        items = []
        for i, (ident, rec, act, t) in enumerate(zip(idents, recs, acts, starts, strict=True)):
            raw = b"no samples %d" % i if rec is None else phyphox_with_g_text(rec).encode()
            info = RecordingInfo(start_time=t, duration_s=12.0, sample_rate_hz=100.0,
                                 format="simulation", activity=act or "unknown")
            items.append(IngestItem(raw, info,
                                    [PeakRow(**p._asdict()) for p in peak_records(ident)]))
        ids = [r.recording_id for r in store.ingest_many("B", items)]
        tracked = track(store.peaks_frame("B"), **SETTINGS)
    return tracked, ids


def test_in_memory_tracking_equals_the_store(crowd, tmp_path):
    idents, recs, acts, starts = crowd
    stored, ids = _stored_tracking(tmp_path, idents, recs, acts, starts)
    # key the in-memory identifications by the store's ids, so the evidence ids compare
    peaks = CrowdPeaks.from_identifications(dict(zip(ids, idents, strict=True)),
                                            dict(zip(ids, acts, strict=True)),
                                            start_times=dict(zip(ids, starts, strict=True)))
    mem = track(peaks, **SETTINGS)

    # the damage is seen, and both roads see the same: windows, modes, comparisons, flags
    assert [w.n_recordings for w in mem.windows] == [8, 9, 8, 8]
    assert [w.in_baseline for w in mem.windows] == [True, True, True, False]
    [flag] = mem.flags
    assert flag.mode_index == 0 and flag.window.start == T0.replace(hour=0) + timedelta(days=21)
    assert -6.0 < flag.shift_pct < -3.0           # FE: -4.5 %
    assert mem.to_dict() == stored.to_dict()
    assert mem.baseline.to_dict() == stored.baseline.to_dict()  # with the evidence ids
    for a, b in zip(mem.windows, stored.windows, strict=True):
        assert a.consensus.to_dict() == b.consensus.to_dict()
        assert [c.recording_ids for c in a.comparisons] == [c.recording_ids for c in b.comparisons]
    assert mem.flags == stored.flags


def test_lists_and_mappings_give_the_same_peaks(crowd):
    idents, _, acts, starts = crowd
    a = CrowdPeaks.from_identifications(idents, acts, start_times=starts)
    b = CrowdPeaks.from_identifications(dict(enumerate(idents)), dict(enumerate(acts)),
                                        start_times=dict(enumerate(starts)))
    for name in ("recording_id", "frequency_hz", "label", "start_time", "recordings",
                 "recording_start_time", "recording_activity"):
        assert np.array_equal(getattr(a, name), getattr(b, name)), name
    # each peak carries its recording's start (UTC, microseconds)
    first = np.searchsorted(a.recordings, a.recording_id)
    assert np.array_equal(a.start_time, a.recording_start_time[first])
    assert a.recording_start_time[0] == np.datetime64("2026-03-02T07:00:00", "us")
    assert a.start_time.dtype == np.dtype("datetime64[us]")


def test_other_time_zones_are_converted_to_utc(crowd):
    idents, _, acts, starts = crowd
    cet = timezone(timedelta(hours=1))
    local = [t.astimezone(cet) for t in starts]
    a = CrowdPeaks.from_identifications(idents, acts, start_times=starts)
    b = CrowdPeaks.from_identifications(idents, acts, start_times=local)
    assert np.array_equal(a.recording_start_time, b.recording_start_time)


def test_start_times_are_checked(crowd):
    idents = crowd[0][:3]
    t = [T0, T0 + timedelta(days=1), T0 + timedelta(days=2)]
    with pytest.raises(InputError, match=r"2 start_times for 3 identifications"):
        CrowdPeaks.from_identifications(idents, start_times=t[:2])
    with pytest.raises(InputError, match=r"start_times\[1\] 2026-03-03T07:00:00 has no time zone"):
        CrowdPeaks.from_identifications(idents, start_times=[T0, t[1].replace(tzinfo=None), t[2]])
    with pytest.raises(InputError, match=r"start_times\[2\] must be a datetime, got str"):
        CrowdPeaks.from_identifications(idents, start_times=[T0, t[1], "2026-03-04"])
    with pytest.raises(InputError, match=r"start_times has no entry for recording 12"):
        CrowdPeaks.from_identifications({10: idents[0], 12: idents[1]}, start_times={10: T0})
    with pytest.raises(InputError, match=r"start_times must be a list of datetimes"):
        CrowdPeaks.from_identifications(idents, start_times=T0)
    with pytest.raises(InputError, match=r"start_times\[0\] must be a datetime, got datetime64"):
        CrowdPeaks.from_identifications(idents, start_times=np.array(
                                            [x.replace(tzinfo=None) for x in t], "datetime64[us]"))
    # any iterable of aware datetimes will do
    a = CrowdPeaks.from_identifications(idents, start_times=tuple(t))
    b = CrowdPeaks.from_identifications(idents, start_times=iter(t))
    assert np.array_equal(a.recording_start_time, b.recording_start_time)


def test_tracking_without_start_times_says_what_is_missing(crowd):
    with pytest.raises(InputError, match="tracking needs the recordings' start times"):
        track(CrowdPeaks.from_identifications(crowd[0]))


def test_recording_start_times_follow_select_and_restrict(crowd):
    idents, _, acts, starts = crowd
    pk = CrowdPeaks.from_identifications({5: idents[0], 3: idents[1], 9: idents[2]},
                                         start_times={5: starts[0], 3: starts[1], 9: starts[2]})
    # sorted with the recordings
    assert list(pk.recordings) == [3, 5, 9]
    assert list(pk.recording_start_time) == [np.datetime64(starts[i].replace(tzinfo=None), "us")
                                             for i in (1, 0, 2)]
    sub = pk.restrict(np.array([9, 3]))
    assert list(sub.recordings) == [3, 9]
    assert list(sub.recording_start_time) == [pk.recording_start_time[0],
                                              pk.recording_start_time[2]]
    sel = pk.select(pk.label == "mode")
    assert np.array_equal(sel.recording_start_time, pk.recording_start_time)
    with pytest.raises(InputError, match="recording_start_time must have one entry per recording"):
        CrowdPeaks(pk.recording_id, pk.frequency_hz, pk.snr, pk.uncertainty_hz, pk.label,
                   pk.recordings, recording_start_time=pk.recording_start_time[:2])
