"""Connection errors, defaults and URL handling (one-line, actionable messages)."""

from __future__ import annotations

import time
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


def test_unreachable_server_fails_fast_with_one_line() -> None:
    t = time.monotonic()
    with pytest.raises(StoreConnectionError, match="cannot connect to database") as err:
        Store("postgresql://someone:secret@127.0.0.1:1/nothing")
    assert time.monotonic() - t < 15
    msg = str(err.value)
    assert "\n" not in msg and "secret" not in msg and "127.0.0.1:1" in msg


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
        ("{dir}/x.db?mode=memory", "{dir}/x.db"),  # no uri=true: SQLite opens the file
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
