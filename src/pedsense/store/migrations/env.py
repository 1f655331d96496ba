"""Alembic environment for pedsense's store (configured programmatically).

:func:`pedsense.store.migrate.alembic_config` builds the Alembic ``Config``; no
``alembic.ini`` is needed. When the caller passes an open connection in
``config.attributes["connection"]`` (as :class:`pedsense.store.Store` does, inside
a locked write transaction), migrations run on it and inside its transaction.
Otherwise an engine is made from the ``sqlalchemy.url`` option.
"""

from __future__ import annotations

from alembic import context

from pedsense.store.engine import WRITE, make_engine, parse_url
from pedsense.store.schema import metadata

config = context.config


def _configure(connection) -> None:  # noqa: ANN001 - alembic passes a Connection
    context.configure(
        connection=connection,
        target_metadata=metadata,
        render_as_batch=True,
        compare_type=True,
    )


def run_offline() -> None:
    """Emit SQL to stdout instead of running it (``alembic upgrade --sql``)."""
    context.configure(
        url=config.get_main_option("sqlalchemy.url"),
        target_metadata=metadata,
        literal_binds=True,
        render_as_batch=True,
    )
    with context.begin_transaction():
        context.run_migrations()


def run_online() -> None:
    """Run the migrations on a live connection."""
    connection = config.attributes.get("connection")
    if connection is not None:
        _configure(connection)
        with context.begin_transaction():
            context.run_migrations()
        return
    engine = make_engine(parse_url(config.get_main_option("sqlalchemy.url")))
    try:
        with engine.connect() as conn:
            conn = conn.execution_options(**{WRITE: True})
            with conn.begin():
                _configure(conn)
                with context.begin_transaction():
                    context.run_migrations()
    finally:
        engine.dispose()


if context.is_offline_mode():
    run_offline()
else:
    run_online()
