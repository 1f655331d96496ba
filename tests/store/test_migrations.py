"""Schema versioning: shipped Alembic migrations, automatic upgrade, refusal of newer schemas."""

from __future__ import annotations

from pathlib import Path

import pytest
import sqlalchemy as sa
from alembic import command
from alembic.autogenerate import compare_metadata
from alembic.runtime.migration import MigrationContext

from pedsense.store import SchemaVersionError, Store, alembic_config, head_revision
from pedsense.store.engine import make_engine, parse_url
from pedsense.store.migrate import MIGRATIONS_DIR, ensure_schema
from pedsense.store.schema import metadata


def _diff(engine: sa.Engine) -> list[object]:
    with engine.connect() as conn:
        return compare_metadata(MigrationContext.configure(conn), metadata)


def test_migrations_ship_inside_the_package() -> None:
    assert (MIGRATIONS_DIR / "env.py").is_file()
    assert (MIGRATIONS_DIR / "versions" / "0001_initial.py").is_file()
    assert (MIGRATIONS_DIR / "versions" / "0002_bridge_mass.py").is_file()
    assert (MIGRATIONS_DIR / "versions" / "0003_signal_hash.py").is_file()
    assert head_revision() == "0003"


def test_a_revision_0001_database_upgrades_keeping_its_bridges(db_url: str, tmp_path: Path) -> None:
    """0002 adds the bridges' optional mass per length; a database made at 0001 opens with
    its rows intact and the mass unknown, and can be given one."""
    cfg = alembic_config(db_url)
    command.upgrade(cfg, "0001")
    engine = make_engine(parse_url(db_url))
    try:
        with engine.begin() as conn:
            conn.exec_driver_sql(
                "INSERT INTO bridges (name, span_m, notes, created_at) "
                "VALUES ('Old', 30.0, 'from 0001', '2026-12-01 00:00:00')")
    finally:
        engine.dispose()
    with Store(db_url, raw_dir=tmp_path / "raw") as s:
        assert s.schema_revision == head_revision()
        (b,) = s.list_bridges()
        assert (b.name, b.span_m, b.notes, b.mass_per_length_kgm) == ("Old", 30.0, "from 0001", None)
        assert b.modal_mass_kg is None
        b = s.set_bridge_mass("old", 400.0)
        assert b.mass_per_length_kgm == 400.0 and b.modal_mass_kg == 6000.0
    engine = make_engine(parse_url(db_url))
    try:
        assert _diff(engine) == []
    finally:
        engine.dispose()
    command.downgrade(cfg, "0001")
    engine = make_engine(parse_url(db_url))
    try:
        cols = {c["name"] for c in sa.inspect(engine).get_columns("bridges")}
        assert "mass_per_length_kgm" not in cols and "span_m" in cols
    finally:
        engine.dispose()


def test_a_revision_0002_database_upgrades_keeping_its_recordings(
    db_url: str, tmp_path: Path
) -> None:
    """0003 adds the recordings' optional sample hash; a recording stored at 0002 keeps its
    row with no hash, a later one with a hash is stored beside it, and the same samples
    again are then refused by the database's unique index itself."""
    cfg = alembic_config(db_url)
    command.upgrade(cfg, "0002")
    engine = make_engine(parse_url(db_url))
    row = ("'2026-12-01 00:00:00'", "20.0", "100.0", "'csv'", "'walking'", "'{}'", "'aa/bb'", "1")
    try:
        with engine.begin() as conn:
            conn.exec_driver_sql(
                "INSERT INTO bridges (name, span_m, notes, created_at) "
                "VALUES ('Old', 30.0, '', '2026-12-01 00:00:00')")
            conn.exec_driver_sql(
                "INSERT INTO recordings (bridge_id, sha256, start_time, duration_s, "
                "sample_rate_hz, format, activity, metadata, raw_path, size_bytes, ingested_at) "
                f"VALUES (1, '{'a' * 64}', {', '.join(row)}, '2026-12-01 00:00:00')")
    finally:
        engine.dispose()
    with Store(db_url, raw_dir=tmp_path / "raw") as s:
        assert s.schema_revision == head_revision()
        (old,) = s.recordings("Old")
        assert old.sha256 == "a" * 64 and old.signal_sha256 is None
    engine = make_engine(parse_url(db_url))
    try:
        assert _diff(engine) == []
        insert = ("INSERT INTO recordings (bridge_id, sha256, signal_sha256, start_time, "
                  "duration_s, sample_rate_hz, format, activity, metadata, raw_path, "
                  "size_bytes, ingested_at) VALUES (1, 'FILE', 'SIG', " + ", ".join(row)
                  + ", '2026-12-01 00:00:00')")
        with engine.begin() as conn:
            conn.exec_driver_sql(insert.replace("FILE", "b" * 64).replace("SIG", "c" * 64))
        with pytest.raises(sa.exc.IntegrityError), engine.begin() as conn:
            conn.exec_driver_sql(insert.replace("FILE", "d" * 64).replace("SIG", "c" * 64))
    finally:
        engine.dispose()
    command.downgrade(cfg, "0002")
    engine = make_engine(parse_url(db_url))
    try:
        cols = {c["name"] for c in sa.inspect(engine).get_columns("recordings")}
        assert "signal_sha256" not in cols and "sha256" in cols
    finally:
        engine.dispose()


def test_revision_template_ships_too() -> None:
    """Needed by ``alembic revision``; pyproject package-data must list store/migrations/*.mako."""
    assert (MIGRATIONS_DIR / "script.py.mako").is_file(), (
        "script.py.mako missing from the installed package: add 'store/migrations/*.mako' "
        "to [tool.setuptools.package-data] in pyproject.toml"
    )


def test_empty_database_migrates_to_exactly_the_models(db_url: str) -> None:
    engine = make_engine(parse_url(db_url))
    try:
        assert ensure_schema(engine) == head_revision()
        tables = set(sa.inspect(engine).get_table_names())
        assert tables == set(metadata.tables) | {"alembic_version"}
        assert _diff(engine) == []
        # the comparison can fail: a missing index is noticed
        with engine.begin() as conn:
            conn.exec_driver_sql("DROP INDEX ix_recordings_sha256")
        assert _diff(engine) != []
    finally:
        engine.dispose()


def test_downgrade_and_upgrade_with_plain_alembic(db_url: str) -> None:
    Store(db_url, raw_dir="unused").close()
    cfg = alembic_config(db_url)
    command.downgrade(cfg, "base")
    engine = make_engine(parse_url(db_url))
    try:
        assert set(sa.inspect(engine).get_table_names()) <= {"alembic_version"}
        command.upgrade(cfg, "head")
        assert _diff(engine) == []
    finally:
        engine.dispose()


def test_reopening_keeps_data(db_url: str, tmp_path: Path) -> None:
    with Store(db_url, raw_dir=tmp_path / "raw") as s:
        s.add_bridge("B", 33.0)
    with Store(db_url, raw_dir=tmp_path / "raw") as s:
        assert [b.name for b in s.list_bridges()] == ["B"]
        assert s.schema_revision == head_revision()


def test_newer_schema_is_refused(db_url: str, tmp_path: Path) -> None:
    Store(db_url, raw_dir=tmp_path / "raw").close()
    engine = make_engine(parse_url(db_url))
    with engine.begin() as conn:
        conn.exec_driver_sql("UPDATE alembic_version SET version_num = '9001'")
    engine.dispose()
    with pytest.raises(SchemaVersionError, match="'9001', newer than this pedsense") as err:
        Store(db_url, raw_dir=tmp_path / "raw")
    assert "\n" not in str(err.value)


def test_foreign_tables_without_version_are_refused(db_url: str, tmp_path: Path) -> None:
    engine = make_engine(parse_url(db_url))
    with engine.begin() as conn:
        conn.exec_driver_sql("CREATE TABLE bridges (id INTEGER PRIMARY KEY, label TEXT)")
    engine.dispose()
    with pytest.raises(SchemaVersionError, match="not created by pedsense"):
        Store(db_url, raw_dir=tmp_path / "raw")


def test_another_applications_database_is_left_alone(db_url: str, tmp_path: Path) -> None:
    """A database that holds some other application's tables (and none of pedsense's) is
    refused, instead of having pedsense's tables added to it."""
    engine = make_engine(parse_url(db_url))
    with engine.begin() as conn:
        conn.exec_driver_sql("CREATE TABLE stuff (id INTEGER PRIMARY KEY, label TEXT)")
    engine.dispose()
    with pytest.raises(SchemaVersionError, match="another application's tables") as err:
        Store(db_url, raw_dir=tmp_path / "raw")
    assert "\n" not in str(err.value)
    engine = make_engine(parse_url(db_url))
    with engine.connect() as conn:
        assert set(sa.inspect(conn).get_table_names()) == {"stuff"}
    engine.dispose()


def test_an_unparsable_url_hides_its_password() -> None:
    from pedsense.store import StoreConnectionError

    with pytest.raises(StoreConnectionError) as err:
        parse_url("postgresql://u:secretpw@127.0.0.1:notaport/x")
    assert "secretpw" not in str(err.value)


def test_an_extension_table_does_not_make_it_another_applications(db_url: str,
                                                                 tmp_path: Path) -> None:
    """PostGIS puts spatial_ref_sys into every new database."""
    engine = make_engine(parse_url(db_url))
    with engine.begin() as conn:
        conn.exec_driver_sql("CREATE TABLE spatial_ref_sys (srid INTEGER PRIMARY KEY)")
    engine.dispose()
    with Store(db_url, raw_dir=tmp_path / "raw") as store:
        assert store.list_bridges() == []


@pytest.mark.parametrize("url, secret", [
    ("postgresql://bob:s3cr@t@dbhost:54x2/db", "s3cr"),
    ("bob:topsecret@dbhost/db", "topsecret"),
])
def test_passwords_with_at_signs_or_without_a_scheme_are_hidden(url: str, secret: str) -> None:
    from pedsense.store import StoreConnectionError

    with pytest.raises(StoreConnectionError) as err:
        parse_url(url)
    assert secret not in str(err.value)
