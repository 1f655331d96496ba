"""``bridge set`` says what its own change did, even with another process changing the bridge.

It used to read the bridge in one transaction and change it in another, and print
"(was X)" from the first read: a change committed in between made X wrong.
"""

from __future__ import annotations

import re
import sqlite3

import sqlalchemy as sa

import pedsense.store.store as store_module


def test_was_is_the_value_the_change_replaced(tmp_path, run_cli, db, monkeypatch):
    path = tmp_path / "mon.db"  # the db fixture's file
    bumps: list[tuple[float, float]] = []  # (span read, span written) by the other writer

    def other_writer(*_args: object) -> None:
        """Another process lengthening the span by 1 m before each connection is used."""
        with sqlite3.connect(path, timeout=10) as con:
            (span,) = con.execute("SELECT span_m FROM bridges WHERE name = 'B'").fetchone()
            con.execute("UPDATE bridges SET span_m = ? WHERE name = 'B'", (span + 1,))
        bumps.append((span, span + 1))

    real = store_module.make_engine

    def engine_with_other_writer(*args: object, **kw: object) -> sa.Engine:
        engine = real(*args, **kw)
        sa.event.listen(engine.pool, "checkout", other_writer)
        return engine

    monkeypatch.setattr(store_module, "make_engine", engine_with_other_writer)
    res = run_cli("bridge", "set", "B", "--span", "50", "--db", db)
    assert res.code == 0, res.err
    said = re.search(r"bridge 'B': span 50 m \(was ([0-9.]+) m\)", res.out)
    assert said, res.out
    # the span this command's change replaced: the last one the other writer set before
    # the change (the writer's later reads see 50, or more)
    replaced = [wrote for read, wrote in bumps if read < 50][-1]
    assert float(said.group(1)) == replaced, (res.out, bumps)
    assert len(bumps) >= 2  # the other writer did run between the command's connections
