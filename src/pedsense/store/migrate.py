"""Schema versioning with Alembic, configured in code (no ``alembic.ini``).

The migration scripts ship inside the package in ``pedsense/store/migrations``.
:func:`ensure_schema` is what :class:`pedsense.store.Store` calls on opening a
database: it brings a new or older database to the head revision, and refuses
one whose revision this pedsense does not know (made by a newer pedsense).

It runs inside one write transaction that first takes a lock (``BEGIN
IMMEDIATE`` on SQLite, a transaction-level advisory lock on PostgreSQL), so two
processes opening a new database at once do not both try to create it.
"""

from __future__ import annotations

from functools import lru_cache
from pathlib import Path

import sqlalchemy as sa
from alembic import command
from alembic.config import Config
from alembic.runtime.migration import MigrationContext
from alembic.script import ScriptDirectory
from sqlalchemy.engine import URL, Engine

from pedsense.store.engine import WRITE
from pedsense.store.errors import SchemaVersionError
from pedsense.store.schema import TABLE_NAMES

MIGRATIONS_DIR = Path(__file__).resolve().parent / "migrations"

#: Arbitrary constant key of the PostgreSQL advisory lock held while migrating.
_PG_LOCK_KEY = 0x70656473  # "peds"


def alembic_config(url: str | URL | None = None) -> Config:
    """An Alembic ``Config`` for pedsense's migrations.

    Usable with ``alembic.command`` directly, e.g. to write a new migration::

        from alembic import command
        command.revision(alembic_config("sqlite:///dev.db"), "add a column",
                         autogenerate=True, rev_id="0002")
    """
    cfg = Config()
    cfg.set_main_option("script_location", str(MIGRATIONS_DIR))
    if url is not None:
        text = url.render_as_string(hide_password=False) if isinstance(url, URL) else url
        cfg.set_main_option("sqlalchemy.url", text.replace("%", "%%"))
    return cfg


@lru_cache(maxsize=1)
def _script() -> ScriptDirectory:
    return ScriptDirectory.from_config(alembic_config())


def head_revision() -> str:
    """The newest schema revision this pedsense knows."""
    head = _script().get_current_head()
    assert head is not None
    return head


def known_revisions() -> set[str]:
    """Every revision id shipped with this pedsense."""
    return {s.revision for s in _script().walk_revisions()}


def current_revision(conn: sa.Connection) -> str | None:
    """The revision a database is at (None: never migrated)."""
    return MigrationContext.configure(conn).get_current_revision()


#: Tables an extension puts into a new database, which do not make it another application's.
EXTENSION_TABLES = frozenset({"spatial_ref_sys"})


def ensure_schema(engine: Engine) -> str:
    """Upgrade the database behind ``engine`` to head if needed; return the head revision.

    Raises
    ------
    SchemaVersionError
        If the database is at a revision this pedsense does not know (a newer
        pedsense made it), or holds pedsense's tables without a version stamp.
    """
    head = head_revision()
    url = engine.url.render_as_string(hide_password=True)
    with engine.connect() as conn:
        conn = conn.execution_options(**{WRITE: True})
        with conn.begin():
            if conn.dialect.name == "postgresql":
                conn.execute(sa.text("SELECT pg_advisory_xact_lock(:k)"), {"k": _PG_LOCK_KEY})
            rev = current_revision(conn)
            if rev == head:
                return head
            if rev is not None and rev not in known_revisions():
                raise SchemaVersionError(
                    f"database {url} has schema revision {rev!r}, newer than this pedsense "
                    f"(knows up to {head!r}): upgrade pedsense to open it"
                )
            if rev is None:
                tables = set(sa.inspect(conn).get_table_names())
                present = tables & set(TABLE_NAMES)
                if present:
                    raise SchemaVersionError(
                        f"database {url} has tables {sorted(present)} but no pedsense schema "
                        "version: it was not created by pedsense; use another database"
                    )
                # tables that database extensions create in a fresh database (PostGIS)
                other = sorted(tables - {"alembic_version"} - EXTENSION_TABLES)
                if other:
                    # never add pedsense's tables to another application's database
                    shown = ", ".join(other[:5]) + (", ..." if len(other) > 5 else "")
                    raise SchemaVersionError(
                        f"database {url} holds another application's tables ({shown}) and no "
                        "pedsense schema: give pedsense a database of its own"
                    )
            cfg = alembic_config()
            cfg.attributes["connection"] = conn
            command.upgrade(cfg, "head")
    return head
