"""Each ingest is one transaction: injected failures, a killed process, two processes at once."""

from __future__ import annotations

import json
import signal
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

import pytest
import sqlalchemy as sa
from store_testdata import make_item

import pedsense.store.store as store_mod
from pedsense.store import Store, StoreError
from pedsense.store import schema as S

WORKER = Path(__file__).with_name("ingest_worker.py")


def _assert_intact(store: Store, numbers: list[int], bridge: str = "B") -> None:
    """The bridge holds exactly recordings ``numbers``, each with all its peaks and raw file."""
    recs = store.recordings(bridge)
    assert sorted(r.metadata["i"] for r in recs) == sorted(numbers)
    for r in recs:
        item = make_item(r.metadata["i"])
        assert store.peaks(r.id) == list(item.peaks)
        assert r.raw_path.read_bytes() == item.raw
    assert store.check_raw(deep=True) == []
    with store.engine.connect() as conn:  # no peak rows without a recording, and vice versa
        n_peak_rows = conn.execute(sa.select(sa.func.count()).select_from(S.peaks)).scalar_one()
    assert n_peak_rows == len(recs)


def test_failure_between_recording_and_peak_rows_rolls_back(
    store: Store, monkeypatch: pytest.MonkeyPatch
) -> None:
    store.add_bridge("B", 33.0)
    store.ingest_many("B", [make_item(i) for i in range(3)])
    seen: list[int] = []

    def boom(conn: sa.Connection, rows: list[dict[str, Any]]) -> None:
        # the recording rows of this ingest are in the (uncommitted) transaction...
        seen.append(conn.execute(sa.select(sa.func.count()).select_from(S.recordings)).scalar_one())
        raise RuntimeError("injected failure")

    monkeypatch.setattr(store_mod, "_insert_peaks", boom)
    it = make_item(3)
    with pytest.raises(RuntimeError, match="injected"):
        store.ingest("B", it.raw, info=it.info, peaks=it.peaks)
    with pytest.raises(RuntimeError, match="injected"):
        store.ingest_many("B", [make_item(i) for i in range(2, 8)])
    assert seen == [4, 8]  # ...the failure hit after they were written
    monkeypatch.undo()
    _assert_intact(store, [0, 1, 2])  # ...and none of them survived
    # the orphan raw files of the failed ingests are harmless: the retry reuses them
    res = store.ingest("B", it.raw, info=it.info, peaks=it.peaks)
    assert res.created
    _assert_intact(store, [0, 1, 2, 3])


def test_database_error_mid_ingest_is_reported_and_rolled_back(
    store: Store, monkeypatch: pytest.MonkeyPatch
) -> None:
    store.add_bridge("B", 33.0)
    store.ingest_many("B", [make_item(0)])

    def dangling(conn: sa.Connection, rows: list[dict[str, Any]]) -> None:
        bad = [dict(r, recording_id=10**6 + k) for k, r in enumerate(rows)]  # FK violation
        conn.execute(sa.insert(S.peaks), bad)

    monkeypatch.setattr(store_mod, "_insert_peaks", dangling)
    with pytest.raises(StoreError, match="nothing stored"):
        store.ingest_many("B", [make_item(1), make_item(2)])
    monkeypatch.undo()
    _assert_intact(store, [0])


def _spawn(spec: dict[str, Any]) -> subprocess.Popen[str]:
    return subprocess.Popen(
        [sys.executable, str(WORKER), json.dumps(spec)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )


def _run_workers(specs: list[dict[str, Any]], tmp_path: Path) -> list[subprocess.Popen[str]]:
    go = tmp_path / "go"
    for k, spec in enumerate(specs):
        spec.update(
            ready=str(tmp_path / f"ready{k}"), go=str(go), out=str(tmp_path / f"out{k}.json")
        )
    procs = [_spawn(spec) for spec in specs]
    deadline = time.monotonic() + 60
    while not all(Path(s["ready"]).exists() for s in specs):
        assert time.monotonic() < deadline, "workers did not start"
        assert all(p.poll() is None for p in procs), [p.communicate() for p in procs]
        time.sleep(0.01)
    go.write_text("go")  # both start at once
    for p in procs:
        p.wait(timeout=90)
    return procs


def test_killed_process_mid_ingest_leaves_no_partial_rows(
    db_url: str, raw_dir: Path, tmp_path: Path
) -> None:
    with Store(db_url, raw_dir=raw_dir) as store:
        store.add_bridge("B", 33.0)
        store.ingest_many("B", [make_item(i) for i in range(4)])
    spec = {
        "url": db_url,
        "raw_dir": str(raw_dir),
        "bridge": "B",
        "items": [4, 5, 6],
        "mode": "crash",
    }
    (proc,) = _run_workers([spec], tmp_path)
    assert proc.returncode == -signal.SIGKILL, proc.communicate()
    with Store(db_url, raw_dir=raw_dir) as store:  # not locked, earlier data intact
        _assert_intact(store, [0, 1, 2, 3])
        assert all(r.created for r in store.ingest_many("B", [make_item(i) for i in (4, 5, 6)]))
        _assert_intact(store, list(range(7)))


def test_two_processes_ingesting_at_once(db_url: str, raw_dir: Path, tmp_path: Path) -> None:
    """Fresh database: both processes migrate, add the bridge and ingest overlapping sets."""
    a = list(range(0, 60))
    b = list(range(89, 29, -1))  # overlaps a on 30..59, in the opposite order
    common = {"url": db_url, "raw_dir": str(raw_dir), "bridge": "B", "ensure_bridge": True}
    procs = _run_workers(
        [dict(common, items=a, mode="single"), dict(common, items=b, mode="many", chunk=7)],
        tmp_path,
    )
    for p in procs:
        out, err = p.communicate()
        assert p.returncode == 0, err
        assert "locked" not in err
    ra = json.loads((tmp_path / "out0.json").read_text())
    rb = json.loads((tmp_path / "out1.json").read_text())
    assert len(ra) == len(a) and len(rb) == len(b)
    # every file was created exactly once, by one of the two; both agree on its id
    created = [sha for _, c, sha in ra + rb if c]
    assert len(created) == len(set(created)) == 90
    ids_a = {sha: rid for rid, _, sha in ra}
    ids_b = {sha: rid for rid, _, sha in rb}
    assert all(ids_a[s] == ids_b[s] for s in ids_a.keys() & ids_b.keys())
    assert len(ids_a.keys() & ids_b.keys()) == 30
    with Store(db_url, raw_dir=raw_dir) as store:
        assert [br.name for br in store.list_bridges()] == ["B"]
        _assert_intact(store, list(range(90)))


def test_lost_unique_race_becomes_a_noop(store: Store, monkeypatch: pytest.MonkeyPatch) -> None:
    """Another process commits the same file between our existence check and our insert."""
    store.add_bridge("B", 33.0)
    first = store.ingest_many("B", [make_item(1), make_item(2)])
    real = Store._existing_ids
    calls = {"n": 0}

    def stale_once(conn: sa.Connection, bridge_id: int, shas: Any) -> dict[str, int]:
        calls["n"] += 1
        if calls["n"] == 1:
            return {}  # the check ran before the other process's commit
        return real(conn, bridge_id, shas)

    monkeypatch.setattr(Store, "_existing_ids", staticmethod(stale_once))
    res = store.ingest_many("B", [make_item(2), make_item(3), make_item(1)])
    assert calls["n"] >= 2  # it did hit the unique violation and redo the transaction
    assert [r.created for r in res] == [False, True, False]
    assert res[0].recording_id == first[1].recording_id
    assert res[2].recording_id == first[0].recording_id
    monkeypatch.undo()
    _assert_intact(store, [1, 2, 3])


def test_many_lost_races_in_a_row_still_store_each_file_once(
    store: Store, monkeypatch: pytest.MonkeyPatch
) -> None:
    """Another process ingesting the same folder one file at a time can commit one of our
    chunk's files before each of our attempts; five attempts were too few for a chunk of
    seven (a PostgreSQL run of test_two_processes_ingesting_at_once failed so). Here the
    existence check inside the transaction is stale six times running."""
    store.add_bridge("B", 33.0)
    first = store.ingest_many("B", [make_item(i) for i in range(7)])
    real = Store._existing_ids
    calls = {"tx": 0}

    def stale(conn: sa.Connection, bridge_id: int, shas: Any) -> dict[str, int]:
        import inspect

        in_tx = any(f.function == "tx" for f in inspect.stack()[1:4])
        if in_tx:
            calls["tx"] += 1
            if calls["tx"] <= 6:
                return {}
        return real(conn, bridge_id, shas)

    monkeypatch.setattr(Store, "_existing_ids", staticmethod(stale))
    res = store.ingest_many("B", [make_item(i) for i in range(7)] + [make_item(7)])
    assert calls["tx"] == 7
    assert [r.created for r in res] == [False] * 7 + [True]
    assert [r.recording_id for r in res[:7]] == [r.recording_id for r in first]
    monkeypatch.undo()
    _assert_intact(store, list(range(8)))


def test_a_unique_violation_that_is_no_race_is_reported_at_once(
    store: Store, monkeypatch: pytest.MonkeyPatch
) -> None:
    """Retrying makes sense only while other processes commit more of the call's files: with
    one file of the chunk stored before and an integrity error of another cause, the ingest
    must fail on its first attempt, not retry once per file."""
    store.add_bridge("B", 33.0)
    store.ingest_many("B", [make_item(0)])
    calls = {"n": 0}

    def refuse(conn: sa.Connection, rows: Any) -> dict[str, int]:
        calls["n"] += 1
        raise sa.exc.IntegrityError("INSERT INTO recordings", {}, Exception("check failed"))

    monkeypatch.setattr(store_mod, "_insert_recordings", refuse)
    with pytest.raises(StoreError, match="database refused the ingest .nothing stored.: "):
        store.ingest_many("B", [make_item(i) for i in range(12)])
    assert calls["n"] == 1
    monkeypatch.undo()
    _assert_intact(store, [0])
