"""Connection errors, defaults and URL handling (one-line, actionable messages)."""

from __future__ import annotations

from pathlib import Path

import pytest

from pedsense.errors import InputError
from pedsense.store import Store, StoreConnectionError, default_url
from pedsense.store.engine import parse_url


@pytest.mark.parametrize(
    ("url", "match"),
    [
        ("not a url", "invalid database URL 'not a url'"),
        ("nosuchdb://host/x", "unsupported database URL"),
    ],
)
def test_bad_urls(url: str, match: str) -> None:
    with pytest.raises(StoreConnectionError, match=match) as err:
        Store(url)
    assert isinstance(err.value, InputError)
    assert "\n" not in str(err.value)


def test_unreachable_server_fails_with_one_line(monkeypatch) -> None:
    """A refused connection is one line without the password; a server that never answers
    cannot hang the command: the driver is given a connect timeout (a timing assertion would
    measure nothing here, as port 1 refuses at once)."""
    import sqlalchemy as sa

    from pedsense.store.engine import CONNECT_TIMEOUT_S

    seen: list[dict] = []
    real = sa.create_engine

    def spy(url, **kwargs):  # noqa: ANN001, ANN202
        seen.append(kwargs)
        return real(url, **kwargs)

    monkeypatch.setattr(sa, "create_engine", spy)
    with pytest.raises(StoreConnectionError, match="cannot connect to database") as err:
        Store("postgresql://someone:secret@127.0.0.1:1/nothing")
    msg = str(err.value)
    assert "\n" not in msg and "secret" not in msg and "127.0.0.1:1" in msg
    assert seen and seen[0]["connect_args"] == {"connect_timeout": CONNECT_TIMEOUT_S}
    assert 0 < CONNECT_TIMEOUT_S <= 30


def test_unwritable_sqlite_location(tmp_path: Path) -> None:
    blocker = tmp_path / "a-file"
    blocker.write_text("x")
    with pytest.raises(StoreConnectionError, match="cannot create the folder"):
        Store(f"sqlite:///{blocker / 'sub' / 'x.db'}")


def test_postgres_urls_use_psycopg3() -> None:
    assert parse_url("postgresql://u@h/db").drivername == "postgresql+psycopg"
    assert parse_url("postgres://u@h/db").drivername == "postgresql+psycopg"
    assert parse_url("postgresql+psycopg://u@h/db").drivername == "postgresql+psycopg"


def test_defaults_follow_the_data_dir(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.delenv("PEDSENSE_DB_URL", raising=False)
    monkeypatch.delenv("PEDSENSE_RAW_DIR", raising=False)
    monkeypatch.setenv("PEDSENSE_DATA_DIR", str(tmp_path / "data"))
    assert default_url() == f"sqlite:///{tmp_path / 'data' / 'pedsense.db'}"
    with Store() as s:
        s.add_bridge("B", 10.0)
        s.ingest_many("B", [(b"x", _info())])
        assert s.raw.root == (tmp_path / "data" / "pedsense-raw").resolve()
    assert (tmp_path / "data" / "pedsense.db").is_file()
    other = tmp_path / "elsewhere.db"
    monkeypatch.setenv("PEDSENSE_DB_URL", f"sqlite:///{other}")
    with Store() as s:
        assert s.list_bridges() == [] and s.raw.root == (tmp_path / "elsewhere-raw").resolve()


def _info():  # noqa: ANN202
    from datetime import UTC, datetime

    from pedsense.store import RecordingInfo

    return RecordingInfo(datetime(2026, 1, 1, tzinfo=UTC), 22.0, 100.0)


@pytest.mark.parametrize(
    ("database", "expect"),
    [
        ("file:{dir}/a.db?uri=true", "{dir}/a.db"),
        ("file:{dir}/a.db?uri=t", "{dir}/a.db"),  # SQLAlchemy's own truth values
        ("file://{dir}/a%2520b.db?uri=true", "{dir}/a b.db"),  # %25 -> % (URL), %20 -> " " (SQLite)
        ("file://localhost{dir}/a.db?mode=ro&uri=true", "{dir}/a.db"),
        ("file://elsewhere{dir}/a.db?uri=true", None),  # SQLite refuses another host itself
        ("file::memory:?cache=shared&uri=true", None),
        ("file:x.db?mode=memory&uri=true", None),
        ("file:x.db?vfs=memdb&uri=true", None),
    ],
)
def test_sqlite_path_is_the_file_the_driver_opens(tmp_path: Path, database: str,
                                                  expect: str | None) -> None:
    from pedsense.store.engine import sqlite_path

    d = str(tmp_path)
    got = sqlite_path(parse_url("sqlite:///" + database.format(dir=d)))
    assert (None if got is None else str(got)) == (None if expect is None else expect.format(dir=d))


def test_a_file_name_without_uri_true_is_refused(tmp_path: Path, monkeypatch) -> None:
    """SQLite reads ``file:...`` as a URI only with ``uri=true``; without it the name would
    be a folder called ``file:`` under the working directory."""
    monkeypatch.chdir(tmp_path)
    with pytest.raises(StoreConnectionError, match=r"only with \?uri=true") as err:
        Store(f"sqlite:///file:{tmp_path}/x.db")
    assert "\n" not in str(err.value)
    assert list(tmp_path.iterdir()) == []


def test_reading_a_missing_uri_database_creates_nothing(tmp_path: Path, monkeypatch) -> None:
    from pedsense.store import StoreNotFoundError
    from pedsense.store.store import default_raw_dir

    monkeypatch.delenv("PEDSENSE_RAW_DIR", raising=False)
    monkeypatch.setenv("PEDSENSE_DATA_DIR", str(tmp_path / "data"))
    target = tmp_path / "mon.db"
    url = f"sqlite:///file:{target}?uri=true"
    with pytest.raises(StoreNotFoundError, match="no pedsense database at"):
        Store(url, create=False)
    assert not target.exists()
    with Store(url, tmp_path / "raw") as s:
        s.add_bridge("B", span_m=30.0)
    assert target.is_file()  # the URI's path is the file SQLite wrote
    with Store(url, tmp_path / "raw", create=False) as s:
        assert [b.name for b in s.list_bridges()] == ["B"]
        assert s.engine.pool.__class__.__name__ != "StaticPool"  # a file: pooled like one
    # a URI store's raw files stay in the data folder, where they always were
    assert default_raw_dir(parse_url(url)) == tmp_path / "data" / "raw"
    assert default_raw_dir(parse_url(f"sqlite:///{target}")) == tmp_path / "mon-raw"


def test_reading_an_empty_file_does_not_turn_it_into_a_database(tmp_path: Path) -> None:
    from pedsense.store import StoreNotFoundError

    target = tmp_path / "empty.db"
    target.touch()
    with pytest.raises(StoreNotFoundError, match=r"\(an empty file\)"):
        Store(f"sqlite:///{target}", create=False)
    assert target.stat().st_size == 0
    with Store(f"sqlite:///{target}", tmp_path / "raw") as s:  # creating is explicit
        assert s.list_bridges() == []
    assert target.stat().st_size > 0


def _corrupted_store(tmp_path: Path, run_cli) -> tuple[str, Path]:
    """A SQLite store with bridges whose pages past the header were overwritten."""
    db = tmp_path / "c.db"
    url = f"sqlite:///{db}"
    for i in range(40):
        assert run_cli("bridge", "add", f"Bridge {i}", "--span", "30", "--notes", "n" * 300,
                       "--db", url).code == 0
    import sqlite3

    sqlite3.connect(db).execute("PRAGMA wal_checkpoint(TRUNCATE)").close()
    data = bytearray(db.read_bytes())
    assert len(data) > 3 * 4096
    data[4096:len(data)] = b"\x5a" * (len(data) - 4096)  # every page but the first
    db.write_bytes(bytes(data))
    return url, db


def test_a_corrupt_database_file_is_one_line_not_a_traceback(tmp_path: Path, run_cli,
                                                             monkeypatch) -> None:
    """Found by the bad-input audit of 2026-12-22: a malformed SQLite file past its
    header connected, then `bridge list` and `bridge status` died with a traceback."""
    monkeypatch.setenv("PEDSENSE_RAW_DIR", str(tmp_path / "raw"))
    url, _ = _corrupted_store(tmp_path, run_cli)
    for args in (("bridge", "list"), ("bridge", "status", "Bridge 1"),
                 ("bridge", "add", "New", "--span", "20")):
        r = run_cli(*args, "--db", url)
        assert r.code == 2, (args, r.err)
        assert r.err.strip().count("\n") == 0 and "malformed" in r.err, (args, r.err)


def test_a_database_locked_past_the_busy_timeout_is_one_line(tmp_path: Path, run_cli,
                                                           monkeypatch) -> None:
    """Another process holding a write lock longer than the busy timeout: `ingest` said so in
    a traceback after the wait (found by the bad-input audit); now one line with a hint."""
    import sqlite3

    import pedsense.store.engine as engine

    monkeypatch.setenv("PEDSENSE_RAW_DIR", str(tmp_path / "raw"))
    monkeypatch.setattr(engine, "SQLITE_BUSY_TIMEOUT_S", 0.3)
    db = tmp_path / "lk.db"
    url = f"sqlite:///{db}"
    assert run_cli("bridge", "add", "L", "--span", "30", "--db", url).code == 0
    holder = sqlite3.connect(db, isolation_level=None)
    try:
        holder.execute("BEGIN EXCLUSIVE")
        r = run_cli("bridge", "add", "M", "--span", "20", "--db", url)
    finally:
        holder.close()
    assert r.code == 2, r.err
    assert r.err.strip().count("\n") == 0 and "locked" in r.err and "try again" in r.err, r.err
    assert run_cli("bridge", "add", "M", "--span", "20", "--db", url).code == 0  # lock gone


def test_a_new_database_that_cannot_get_its_schema_leaves_no_file(tmp_path: Path, run_cli,
                                                                 monkeypatch) -> None:
    """A full disk while the first `bridge add` creates the tables (the audit made one on a
    20 kB tmpfs): one line, exit 2, and no tableless database file left behind."""
    import sqlalchemy as sa

    import pedsense.store.store as store_mod

    def full(engine):
        with engine.connect() as conn:  # SQLite has written its first page by now
            conn.exec_driver_sql("PRAGMA user_version")
        raise sa.exc.OperationalError("CREATE TABLE bridges ...", {},
                                      Exception("database or disk is full"))

    monkeypatch.setenv("PEDSENSE_RAW_DIR", str(tmp_path / "raw"))
    monkeypatch.setattr(store_mod, "ensure_schema", full)
    db = tmp_path / "new.db"
    r = run_cli("bridge", "add", "B", "--span", "30", "--db", f"sqlite:///{db}")
    assert r.code == 2 and r.err.strip().count("\n") == 0 and "disk is full" in r.err, r.err
    assert not list(tmp_path.glob("new.db*"))


def test_only_a_tableless_sqlite_file_is_removed(tmp_path: Path) -> None:
    import sqlite3

    from pedsense.store.store import _remove_if_tableless

    empty, used = tmp_path / "empty.db", tmp_path / "used.db"
    sqlite3.connect(empty).execute("PRAGMA journal_mode=WAL").close()
    c = sqlite3.connect(used)
    c.execute("CREATE TABLE t (x)")
    c.commit()
    c.close()
    _remove_if_tableless(empty)
    _remove_if_tableless(used)
    assert not empty.exists() and used.exists()


def test_a_sqlite_option_the_driver_would_drop_is_refused(tmp_path: Path, run_cli,
                                                         monkeypatch) -> None:
    """`?mode=ro` on a plain SQLite URL was dropped by the driver (one warning) and the
    "read-only" database written (the bad-input audit): now refused, naming the URI form."""
    monkeypatch.setenv("PEDSENSE_RAW_DIR", str(tmp_path / "raw"))
    db = tmp_path / "q.db"
    assert run_cli("bridge", "add", "A", "--span", "30", "--db", f"sqlite:///{db}").code == 0
    r = run_cli("bridge", "add", "B", "--span", "30", "--db", f"sqlite:///{db}?mode=ro")
    assert r.code == 2 and r.err.strip().count("\n") == 0, r.err
    assert "ignores mode" in r.err and f"sqlite:///file:{db}?mode=ro&uri=true" in r.err
    r = run_cli("bridge", "list", "--db", f"sqlite:///file:{db}?mode=ro&uri=true")
    assert r.code == 0 and "A\t" in r.out and "B\t" not in r.out, (r.out, r.err)
    assert run_cli("bridge", "list", "--db", f"sqlite:///{db}?timeout=5").code == 0
    # without uri=true SQLite would open the file itself (it did, until 2026-12-22)
    r = run_cli("bridge", "list", "--db", f"sqlite:///{db}?mode=memory")
    assert r.code == 2 and "ignores mode" in r.err, r.err
