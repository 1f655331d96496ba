"""``Store.change_bridge``: the bridge before and after one change, from its own transaction
(``bridge set`` prints "(was ...)" from it); ``update_bridge`` still returns the bridge."""

from __future__ import annotations

import pytest

from pedsense.store import Bridge, DuplicateBridgeError, Store, UnknownBridgeError


def test_before_and_after_of_one_change(store: Store) -> None:
    store.add_bridge("Millbrook", 33.0, notes="old", mass_per_length_kgm=224.0)
    before, after = store.change_bridge("millbrook", new_name="Mill Brook", span_m=34.5,
                                        mass_per_length_kgm=None)
    assert (before.name, before.span_m, before.notes, before.mass_per_length_kgm) == (
        "Millbrook", 33.0, "old", 224.0)
    assert (after.name, after.span_m, after.notes, after.mass_per_length_kgm) == (
        "Mill Brook", 34.5, "old", None)
    assert before.id == after.id and before.created_at == after.created_at
    assert store.get_bridge("Mill Brook") == after
    # the next change's "before" is this change's "after"
    change = store.change_bridge("Mill Brook", notes="new")
    assert change.before == after and change.after.notes == "new"
    # nothing given: nothing changes, before == after
    same = store.change_bridge("Mill Brook")
    assert same.before == same.after == change.after


def test_update_bridge_still_returns_the_changed_bridge(store: Store) -> None:
    store.add_bridge("B", 20.0)
    b = store.update_bridge("B", span_m=21.0)
    assert isinstance(b, Bridge) and b.span_m == 21.0 and b == store.get_bridge("B")


def test_a_refused_change_changes_nothing(store: Store) -> None:
    store.add_bridge("B", 20.0)
    store.add_bridge("C", 30.0)
    with pytest.raises(DuplicateBridgeError):
        store.change_bridge("B", new_name="c", span_m=25.0)
    with pytest.raises(UnknownBridgeError):
        store.change_bridge("Nope", span_m=25.0)
    assert store.get_bridge("B").span_m == 20.0


@pytest.mark.parametrize("db_url", ["postgresql"], indirect=True)
def test_before_is_read_after_a_concurrent_change_commits(store: Store) -> None:
    """On PostgreSQL (READ COMMITTED) a plain read of the row would not wait for another
    transaction's uncommitted change: ``before`` would be the value that change replaces.
    The change locks the row first, so it waits and sees the other change. (PostgreSQL
    only: on SQLite, BEGIN IMMEDIATE lets no other writer in at all.)"""
    import threading
    import time

    import sqlalchemy as sa

    assert store.backend == "postgresql"
    store.add_bridge("B", 33.0)
    other = sa.create_engine(store.engine.url)
    result: list[object] = []
    with other.connect() as conn:
        tx = conn.begin()
        conn.execute(sa.text("UPDATE bridges SET span_m = 40 WHERE name = 'B'"))  # row locked
        worker = threading.Thread(target=lambda: result.append(
            store.change_bridge("B", span_m=50.0)))
        worker.start()
        deadline = time.monotonic() + 20
        waiting = 0
        while not waiting and time.monotonic() < deadline and worker.is_alive():
            waiting = conn.execute(sa.text(
                "SELECT count(*) FROM pg_stat_activity WHERE wait_event_type = 'Lock' "
                "AND datname = current_database()")).scalar_one()
            time.sleep(0.02)
        assert waiting, "the change did not wait for the other transaction's row lock"
        tx.commit()
    worker.join(20)
    other.dispose()
    (change,) = result
    assert change.before.span_m == 40.0 and change.after.span_m == 50.0
