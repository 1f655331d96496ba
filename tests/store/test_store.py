"""Store behaviour on both backends: bridges, ingest, reads, consensus, raw folder."""

from __future__ import annotations

import os
import stat
from datetime import UTC, datetime, timedelta, timezone
from pathlib import Path

import numpy as np
import pytest
from store_testdata import T0, make_item

from pedsense.errors import InputError
from pedsense.store import (
    ConsensusMode,
    DuplicateBridgeError,
    IngestItem,
    PeakRow,
    RecordingInfo,
    Store,
    TimeWindow,
    UnknownBridgeError,
    sha256_of,
)


def test_bridges(store: Store) -> None:
    a = store.add_bridge("Millbrook", 33.0, notes="steel box")
    store.add_bridge("Ashford", span_m=21.5)
    assert a.name == "Millbrook" and a.span_m == 33.0 and a.notes == "steel box"
    assert a.created_at.tzinfo is not None
    assert [b.name for b in store.list_bridges()] == ["Ashford", "Millbrook"]
    assert store.get_bridge("Millbrook") == a
    with pytest.raises(DuplicateBridgeError, match="'Millbrook' already exists"):
        store.add_bridge("Millbrook", 10.0)
    with pytest.raises(
        UnknownBridgeError, match="unknown bridge 'Nope'.*known: Ashford, Millbrook"
    ):
        store.get_bridge("Nope")
    for bad in (0, -3, float("nan"), "x"):
        with pytest.raises(InputError, match="span"):
            store.add_bridge("Other", bad)  # type: ignore[arg-type]
    with pytest.raises(InputError, match="name"):
        store.add_bridge("  ", 10.0)
    with pytest.raises(DuplicateBridgeError, match="already exists as 'Millbrook'"):
        store.add_bridge("millbrook ", 10.0)
    with pytest.raises(InputError, match="control character"):
        store.add_bridge("Mill\nbrook", 10.0)
    assert store.get_bridge("millbrook").name == "Millbrook"
    store.add_bridge("Ölbrücke", 12.0)
    with pytest.raises(DuplicateBridgeError, match="as 'Ölbrücke'"):
        store.add_bridge("ölbrücke", 12.0)
    store.add_bridge("پل‌عابر", 12.0)  # a zero-width non-joiner is part of the name


def test_bridge_mass_per_length(store: Store) -> None:
    a = store.add_bridge("Heavy", 30.0, mass_per_length_kgm=500.0)
    assert a.mass_per_length_kgm == 500.0 and a.modal_mass_kg == 7500.0
    assert store.get_bridge("Heavy") == a
    b = store.add_bridge("Unknown", 20.0)
    assert b.mass_per_length_kgm is None and b.modal_mass_kg is None
    assert store.set_bridge_mass("unknown", 250).mass_per_length_kgm == 250.0
    assert store.get_bridge("Unknown").modal_mass_kg == 2500.0
    assert store.set_bridge_mass("Unknown", None).mass_per_length_kgm is None
    for bad in (0, -1, float("nan"), float("inf"), "heavy"):
        with pytest.raises(InputError, match="mass per length"):
            store.add_bridge("Other", 10.0, mass_per_length_kgm=bad)  # type: ignore[arg-type]
        with pytest.raises(InputError, match="mass per length"):
            store.set_bridge_mass("Heavy", bad)  # type: ignore[arg-type]
    assert [x.name for x in store.list_bridges()] == ["Heavy", "Unknown"]
    assert store.get_bridge("Heavy").mass_per_length_kgm == 500.0
    with pytest.raises(UnknownBridgeError, match="unknown bridge 'Nope'.*known: Heavy, Unknown"):
        store.set_bridge_mass("Nope", 300.0)


def test_ingest_roundtrip_and_duplicate_is_noop(store: Store, tmp_path: Path) -> None:
    store.add_bridge("B", 33.0)
    item = make_item(1)
    src = tmp_path / "crossing.csv"
    src.write_bytes(item.raw)  # type: ignore[arg-type]
    info = RecordingInfo(
        start_time=datetime(2026, 3, 1, 10, 0, tzinfo=timezone(timedelta(hours=2))),
        duration_s=22.0,
        sample_rate_hz=100.0,
        format="phyphox",
        device="Pixel 7",
        activity="walking",
        pedestrian_mass_kg=72.5,
        metadata={"vertical_method": "gravity", "nested": {"a": [1, 2]}},
    )
    res = store.ingest("B", src, info=info, peaks=item.peaks)
    assert res.created and res.sha256 == sha256_of(src)
    assert "stored as recording" in res.message

    again = store.ingest("B", item.raw, info=info, peaks=[])  # same bytes, given as bytes
    assert not again.created and again.recording_id == res.recording_id
    assert "already stored" in again.message
    assert store.recording_count("B") == 1

    (rec,) = store.recordings("B")
    assert rec.id == res.recording_id and rec.bridge == "B"
    assert rec.start_time == datetime(2026, 3, 1, 8, 0, tzinfo=UTC)
    assert rec.start_time.tzinfo is not None and rec.start_time.utcoffset() == timedelta(0)
    assert (rec.format, rec.device, rec.activity) == ("phyphox", "Pixel 7", "walking")
    assert rec.pedestrian_mass_kg == 72.5 and rec.duration_s == 22.0
    assert rec.sample_rate_hz == 100.0
    assert rec.source_name == "crossing.csv"  # defaulted from the path
    assert rec.metadata == {"vertical_method": "gravity", "nested": {"a": [1, 2]}}
    assert rec.size_bytes == len(item.raw)  # type: ignore[arg-type]
    # raw file: unchanged bytes, content-addressed, read-only
    assert rec.raw_relpath == f"{res.sha256[:2]}/{res.sha256[2:]}"
    assert rec.raw_path.read_bytes() == src.read_bytes()
    assert not rec.raw_path.stat().st_mode & (stat.S_IWUSR | stat.S_IWGRP | stat.S_IWOTH)
    assert store.get_recording(rec.id) == rec
    # peaks come back exactly, in order, None kept as None
    assert store.peaks(rec.id) == list(item.peaks)
    assert store.check_raw(deep=True) == []


def test_same_samples_from_another_file_are_stored_once(store: Store) -> None:
    """A recording whose ``signal_sha256`` is stored for the bridge (from a different file),
    or comes earlier in the same call, is a no-op that says so; its file is not kept. The
    same samples on another bridge, and recordings with no hash, are stored as before."""
    store.add_bridge("A", 30.0)
    store.add_bridge("B", 30.0)
    sig, other = "5" * 64, "6" * 64
    a, b, c, d = (make_item(k) for k in (1, 2, 3, 4))

    def with_sig(item: IngestItem, h: str | None) -> IngestItem:
        info = RecordingInfo(**{**item.info.__dict__, "signal_sha256": h})
        return IngestItem(item.raw, info, item.peaks)

    first = store.ingest("A", a.raw, info=with_sig(a, sig).info, peaks=a.peaks)
    assert first.created and not first.same_samples
    (rec,) = store.recordings("A")
    assert rec.signal_sha256 == sig
    blobs = len(list(store.raw.iter_blobs()))
    again = store.ingest("A", b.raw, info=with_sig(b, sig).info, peaks=b.peaks)
    assert not again.created and again.same_samples
    assert again.recording_id == first.recording_id and again.sha256 == sha256_of(b.raw)
    assert "same samples as recording" in again.message
    assert len(list(store.raw.iter_blobs())) == blobs  # the second file is not kept
    # the same file again is an ordinary file duplicate, not "same samples"
    same_file = store.ingest("A", a.raw, info=with_sig(a, sig).info, peaks=a.peaks)
    assert not same_file.created and not same_file.same_samples
    # within one call: the first of two files with the same samples is stored
    res = store.ingest_many("A", [with_sig(c, other), with_sig(d, other), with_sig(d, None)])
    assert [(r.created, r.same_samples) for r in res] == [(True, False), (False, True),
                                                          (True, False)]
    assert res[1].recording_id == res[0].recording_id
    assert store.recording_count("A") == 3
    # another bridge: stored
    assert store.ingest("B", b.raw, info=with_sig(b, sig).info, peaks=b.peaks).created
    with pytest.raises(InputError, match="signal_sha256"):
        RecordingInfo(**{**a.info.__dict__, "signal_sha256": "XYZ"})


def test_same_file_on_two_bridges_is_two_recordings_one_raw_file(store: Store) -> None:
    store.add_bridge("A", 30.0)
    store.add_bridge("B", 40.0)
    item = make_item(7)
    ra = store.ingest("A", item.raw, info=item.info, peaks=item.peaks)
    rb = store.ingest("B", item.raw, info=item.info, peaks=item.peaks)
    assert ra.created and rb.created and ra.recording_id != rb.recording_id
    assert ra.sha256 == rb.sha256
    assert len(list(store.raw.iter_blobs())) == 1


def test_unknown_bridge_writes_nothing(store: Store) -> None:
    item = make_item(1)
    with pytest.raises(UnknownBridgeError, match="no bridges yet"):
        store.ingest("Ghost", item.raw, info=item.info, peaks=item.peaks)
    assert list(store.raw.iter_blobs()) == []


def test_ingest_many(store: Store) -> None:
    store.add_bridge("B", 33.0)
    first = store.ingest_many("B", [make_item(i) for i in range(5)])
    assert [r.created for r in first] == [True] * 5
    assert len({r.recording_id for r in first}) == 5
    batch = [make_item(i) for i in (3, 5, 6, 5, 4)]  # 3, 4 stored; 5 twice in the batch
    res = store.ingest_many("B", batch)
    assert [r.created for r in res] == [False, True, True, False, False]
    assert res[1].recording_id == res[3].recording_id
    assert res[0].recording_id == first[3].recording_id
    assert res[4].recording_id == first[4].recording_id
    assert store.recording_count("B") == 7
    assert store.ingest_many("B", []) == []
    # tuples work too
    (r,) = store.ingest_many("B", [(make_item(9).raw, make_item(9).info, make_item(9).peaks)])
    assert r.created
    for rec in store.recordings("B"):
        i = rec.metadata["i"]
        assert store.peaks(rec.id) == list(make_item(i).peaks)


def test_start_time_sources(store: Store) -> None:
    """Recordings counted by metadata["start_time_source"] (one grouped JSON query), within
    [since, until); "unknown" where the metadata does not say."""
    from dataclasses import replace

    store.add_bridge("B", 33.0)
    store.add_bridge("Other", 20.0)
    assert store.start_time_sources("B") == {}
    sources = ["recording", "file modification time", None, "file modification time", ""]
    items = []
    for i, src in enumerate(sources):
        it = make_item(i)
        meta = dict(it.info.metadata)
        if src is not None:
            meta["start_time_source"] = src
        items.append(IngestItem(it.raw, replace(it.info, metadata=meta), it.peaks))
    store.ingest_many("B", items)
    store.ingest_many("Other", [items[1]])
    assert store.start_time_sources("B") == {"file modification time": 2, "recording": 1,
                                             "unknown": 2}
    assert store.start_time_sources("Other") == {"file modification time": 1}
    # the same half-open window as the other reads (recording i starts at T0 + i minutes)
    assert store.start_time_sources("B", since=T0 + timedelta(minutes=1),
                                    until=T0 + timedelta(minutes=3)) == {
        "file modification time": 1, "unknown": 1}
    with pytest.raises(UnknownBridgeError, match="unknown bridge 'nope'.*known: B, Other"):
        store.start_time_sources("nope")


def test_peaks_frame(store: Store) -> None:
    store.add_bridge("B", 33.0)
    store.add_bridge("Other", 20.0)
    items = [make_item(i, n_peaks=1 + i % 4) for i in range(12)]
    items.append(IngestItem(b"no peaks at all", RecordingInfo(T0 + timedelta(minutes=5.5), 10, 50)))
    res = store.ingest_many("B", items)
    store.ingest_many("Other", [make_item(100 + i) for i in range(3)])

    f = store.peaks_frame("B")
    ids = {r.recording_id for r in res}
    assert f.n_recordings == 13 and set(f.recordings.tolist()) == ids
    assert np.all(np.diff(f.recordings) > 0)
    assert len(f) == sum(len(it.peaks) for it in items)
    assert set(dict(f)) == set(f.COLUMNS)
    # every per-peak value equals what was ingested
    by_id = {r.recording_id: it for r, it in zip(res, items, strict=True)}
    for k in range(len(f)):
        it = by_id[int(f.recording_id[k])]
        p = it.peaks[int(f.rank[k])]
        assert f.frequency_hz[k] == p.frequency_hz
        assert f.amplitude[k] == p.amplitude
        assert (np.isnan(f.snr[k]) and p.snr is None) or f.snr[k] == p.snr
        assert (np.isnan(f.uncertainty_hz[k]) and p.uncertainty_hz is None) or (
            f.uncertainty_hz[k] == p.uncertainty_hz
        )
        assert f.label[k] == p.label
        assert f.start_time[k] == np.datetime64(
            it.info.start_time.replace(tzinfo=None).isoformat(), "us"
        )
    assert f.start_time.dtype == np.dtype("datetime64[us]")
    assert f.frequency_hz.dtype == np.float64 and f.recording_id.dtype == np.int64
    # the declared activity of every recording, aligned with f.recordings
    act_of = {r.recording_id: it.info.activity for r, it in zip(res, items, strict=True)}
    assert f.recording_activity.tolist() == [act_of[int(i)] for i in f.recordings]
    assert "unknown" in f.recording_activity.tolist()  # the item ingested without one
    # ... which the consensus reads: declared walkers are walkers, declared standing or
    # jumping ones are not even with a gait comb (every item with i % 4 >= 1 has a pacing
    # peak); a recording without a declared activity is a walker by its comb
    from pedsense.crowd import CrowdPeaks

    walkers = {r.recording_id for r, it in zip(res, items, strict=True)
               if it.info.activity == "walking"}
    assert set(CrowdPeaks.from_frame(f).walker_recordings().tolist()) == walkers

    # time window [since, until): recordings 2..5 (minutes 2, 3, 4, 5) and the 5.5 one
    g = store.peaks_frame("B", since=T0 + timedelta(minutes=2), until=T0 + timedelta(minutes=6))
    assert g.n_recordings == 5
    assert set(np.unique(g.recording_id).tolist()) == {res[i].recording_id for i in (2, 3, 4, 5)}

    # labels: only "mode" peaks remain, but all recordings still listed
    h = store.peaks_frame("B", labels=["mode"])
    assert h.n_recordings == 13 and len(h) == 12 and set(h.label.tolist()) == {"mode"}
    assert np.all(h.rank == 0)

    empty = store.peaks_frame("B", since=T0 + timedelta(days=10))
    assert len(empty) == 0 and empty.n_recordings == 0
    assert empty.frequency_hz.dtype == np.float64

    # a recording stored without a declared activity is a walker by its gait comb
    undeclared = make_item(50, n_peaks=2)  # a "mode" and a "pacing" peak
    info = undeclared.info
    undeclared = IngestItem(undeclared.raw, RecordingInfo(info.start_time, info.duration_s,
                                                          info.sample_rate_hz), undeclared.peaks)
    rid = store.ingest_many("B", [undeclared])[0].recording_id
    assert rid in CrowdPeaks.from_frame(store.peaks_frame("B")).walker_recordings().tolist()


def test_validation_happens_before_anything_is_written(store: Store) -> None:
    store.add_bridge("B", 33.0)
    with pytest.raises(InputError, match="time zone"):
        RecordingInfo(datetime(2026, 1, 1), 22.0, 100.0)
    with pytest.raises(InputError, match="frequency_hz"):
        PeakRow(float("nan"), 1.0)
    with pytest.raises(InputError, match="frequency_hz"):
        PeakRow(-1.0, 1.0)
    with pytest.raises(InputError, match="at most 32"):
        PeakRow(1.0, 1.0, label="x" * 33)
    with pytest.raises(InputError, match="duration_s"):
        RecordingInfo(T0, 0.0, 100.0)
    bad_meta = RecordingInfo(T0, 22.0, 100.0, metadata={"x": {1, 2}})
    with pytest.raises(InputError, match="JSON"):
        store.ingest("B", b"abc", info=bad_meta, peaks=[])
    with pytest.raises(InputError, match="PeakRow"):
        store.ingest("B", b"abc", info=make_item(0).info, peaks=[(3.5, 1.0)])  # type: ignore[list-item]
    assert store.recording_count("B") == 0
    assert list(store.raw.iter_blobs()) == []
    with pytest.raises(InputError, match="cannot read raw file"):
        store.ingest("B", "/nonexistent/file.csv", info=make_item(0).info)
    assert store.recording_count("B") == 0


def test_consensus(store: Store) -> None:
    store.add_bridge("B", 33.0)
    res = store.ingest_many("B", [make_item(i) for i in range(10)])  # minutes 0..9
    w1 = TimeWindow(T0, T0 + timedelta(minutes=5))
    w2 = (T0 + timedelta(minutes=5), T0 + timedelta(minutes=10))
    ids = [r.recording_id for r in res]
    m_hi = ConsensusMode(14.3, 14.2, 14.4, 0.05, 3, tuple(ids[:3]))
    m_lo = ConsensusMode(3.55, 3.54, 3.56, 0.01, 5, tuple(ids[:5]))
    c1 = store.save_consensus("B", w1, [m_hi, m_lo], scheme="custom", params={"k": 5})
    assert [m.frequency_hz for m in c1.modes] == [3.55, 14.3]  # ascending
    assert c1.n_recordings == 5  # counted from the store
    later = datetime.now(UTC) + timedelta(seconds=1)
    c1b = store.save_consensus("B", w1, [m_lo], scheme="custom", computed_at=later)
    c2 = store.save_consensus("B", w2, [], scheme="custom", n_recordings=42)
    store.save_consensus("B", (T0, T0 + timedelta(days=1)), [m_lo], scheme="day")

    hist = store.consensus_history("B", scheme="custom")
    assert [c.id for c in hist] == [c1b.id, c2.id]
    assert hist[0].modes == (m_lo,) and hist[1].n_recordings == 42 and hist[1].modes == ()
    full = store.consensus_history("B", scheme="custom", latest_only=False)
    assert [c.id for c in full] == [c1.id, c1b.id, c2.id]
    assert full[0].modes == (m_lo, m_hi) and full[0].params == {"k": 5}
    assert full[0].window == w1 and full[0].modes[1].recording_ids == tuple(ids[:3])
    assert len(store.consensus_history("B")) == 3
    assert len(store.consensus_history("B", since=T0 + timedelta(minutes=1))) == 1
    latest = store.latest_consensus("B", scheme="custom")
    assert latest is not None and latest.id == c1b.id
    with pytest.raises(InputError, match="ci_low_hz"):
        ConsensusMode(3.5, 3.6, 3.7, 0.0, 1)
    with pytest.raises(InputError, match="after start"):
        TimeWindow(T0, T0)


def test_check_raw_and_gc(store: Store) -> None:
    store.add_bridge("B", 33.0)
    (r,) = store.ingest_many("B", [make_item(1)])
    orphan = store.raw.put(b"orphan of a failed ingest")
    assert store.check_raw() == []
    # young orphans are spared (an ingest may be in flight), old ones go
    assert store.gc_raw(min_age_s=3600) == []
    old = store.raw.path(orphan.sha256)
    os.utime(old, (1e9, 1e9))
    assert store.gc_raw(min_age_s=3600, dry_run=True) == [old] and old.exists()
    assert store.gc_raw(min_age_s=3600) == [old] and not old.exists()
    kept = store.raw.path(r.sha256)
    assert kept.exists()
    kept.unlink()
    (problem,) = store.check_raw()
    assert f"recording {r.recording_id}" in problem and "missing" in problem
