"""Removing recordings (an ingest into the wrong bridge undone) on both backends: all or
nothing, peaks and the saved consensus windows computed with them go too, the rest stays."""

from __future__ import annotations

from datetime import timedelta

import pytest
from store_testdata import T0, make_item

from pedsense.errors import InputError
from pedsense.store import ConsensusMode, Store, TimeWindow


def _setup(store: Store) -> tuple[list[int], list[int]]:
    store.add_bridge("B", 33.0)
    store.add_bridge("C", 20.0)
    b_ids = [r.recording_id for r in store.ingest_many("B", [make_item(i) for i in range(10)])]
    c_ids = [r.recording_id for r in store.ingest_many("C", [make_item(i) for i in (20, 21)])]
    return b_ids, c_ids


def test_remove_recordings_and_what_was_computed_with_them(store: Store) -> None:
    b_ids, c_ids = _setup(store)  # B's recordings start at minutes 0..9
    early = TimeWindow(T0, T0 + timedelta(minutes=5))
    late = TimeWindow(T0 + timedelta(minutes=5), T0 + timedelta(minutes=10))
    mode = ConsensusMode(3.55, 3.54, 3.56, 0.01, 5, tuple(b_ids[:5]))
    store.save_consensus("B", early, [mode], scheme="custom")
    store.save_consensus("B", early, [mode], scheme="day")  # the same span, another scheme
    store.save_consensus("B", late, [], scheme="custom")
    store.save_consensus("C", early, [], scheme="custom")  # another bridge's history

    res = store.remove_recordings("B", [b_ids[2], b_ids[1]])  # minutes 1 and 2: early window
    assert [r.id for r in res.recordings] == sorted(b_ids[1:3])
    assert sorted(r.source_name for r in res.recordings) == ["rec00001.csv", "rec00002.csv"]
    assert res.consensus_windows == 2
    left = [r.id for r in store.recordings("B")]
    assert left == [i for i in b_ids if i not in b_ids[1:3]]
    with pytest.raises(InputError, match=f"no recording with id {b_ids[1]}"):
        store.peaks(b_ids[1])
    assert len(store.peaks(b_ids[0])) == 4
    assert [c.window for c in store.consensus_history("B")] == [late]
    assert len(store.consensus_history("C")) == 1
    assert store.recording_count("C") == len(c_ids)
    assert store.peaks_frame("B").n_recordings == 8
    # the raw file stays (nothing lost), and the same file can be ingested again
    assert res.recordings[0].raw_path.is_file()
    again = store.ingest("B", make_item(1).raw, info=make_item(1).info, peaks=make_item(1).peaks)
    assert again.created and again.recording_id not in b_ids


def test_remove_is_all_or_nothing(store: Store) -> None:
    b_ids, c_ids = _setup(store)
    with pytest.raises(InputError, match=rf"recording {c_ids[0]} is of bridge 'C', not 'B'; "
                                         "nothing removed"):
        store.remove_recordings("B", [b_ids[0], c_ids[0]])
    missing = max(b_ids + c_ids) + 100
    with pytest.raises(InputError, match=f"no recording with id {missing}; nothing removed"):
        store.remove_recordings("B", [b_ids[0], missing])
    with pytest.raises(InputError, match="no recording with id 2147483648; nothing removed"):
        store.remove_recordings("B", [2**31])  # beyond the 32-bit id column: no such recording
    assert store.recording_ids("B", 1, 10**30) == sorted(b_ids)
    assert store.recording_ids("C", 5, 4) == []
    for bad in ([0], [-3], [1.5], ["7"], [True]):
        with pytest.raises(InputError, match="positive whole numbers"):
            store.remove_recordings("B", bad)
    with pytest.raises(InputError, match="no recording ids given"):
        store.remove_recordings("B", [])
    dry = store.remove_recordings("B", b_ids[:3], dry_run=True)
    assert [r.id for r in dry.recordings] == sorted(b_ids[:3])
    assert store.recording_count("B") == 10 and store.recording_count("C") == 2


def test_update_and_remove_a_bridge(store: Store) -> None:
    from pedsense.store import DuplicateBridgeError

    b_ids, c_ids = _setup(store)
    store.save_consensus("C", TimeWindow(T0, T0 + timedelta(days=1)), [], scheme="day")
    b = store.update_bridge("b", new_name="Millbrook", span_m=34.0, notes="typo fixed",
                            mass_per_length_kgm=224.0)
    assert (b.name, b.span_m, b.notes, b.mass_per_length_kgm) == ("Millbrook", 34.0,
                                                                  "typo fixed", 224.0)
    assert store.recording_count("Millbrook") == len(b_ids)  # the recordings follow the name
    assert store.update_bridge("Millbrook", new_name="MILLBROOK").name == "MILLBROOK"
    assert store.update_bridge("MILLBROOK", mass_per_length_kgm=None).mass_per_length_kgm is None
    assert store.update_bridge("MILLBROOK").span_m == 34.0  # nothing given: nothing changes
    with pytest.raises(DuplicateBridgeError, match="bridge 'c' already exists as 'C'"):
        store.update_bridge("MILLBROOK", new_name="c")
    with pytest.raises(InputError, match="bridge span must be between"):
        store.update_bridge("MILLBROOK", span_m=1e9)
    with pytest.raises(InputError, match="bridge 'C' has 2 recording"):
        store.remove_bridge("C")
    assert store.recording_count("C") == 2
    assert store.remove_bridge("C", with_recordings=True) == 2
    assert [x.name for x in store.list_bridges()] == ["MILLBROOK"]
    assert store.recording_count("MILLBROOK") == len(b_ids)
    with pytest.raises(InputError, match="no recording with id"):
        store.get_recording(c_ids[0])
    store.add_bridge("C", 20.0)  # the name is free again, with no history
    assert store.consensus_history("C") == [] and store.recording_count("C") == 0
    assert store.remove_bridge("C") == 0
