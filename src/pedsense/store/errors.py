"""Exceptions raised by :mod:`pedsense.store`.

All derive from :class:`StoreError`, itself an :class:`pedsense.errors.InputError`,
so the CLI prints their one-line message and exits with code 2.
"""

from __future__ import annotations

from pedsense.errors import InputError


class StoreError(InputError):
    """A request the store cannot satisfy (bad URL, unknown bridge, ...)."""


class UnknownBridgeError(StoreError):
    """The named bridge is not in the database. ``bridge``: the name asked for; ``summary``:
    the message without its advice on how to add it (a caller words that itself; both
    ``None`` where not known)."""

    def __init__(self, message: str, *, bridge: str | None = None,
                 summary: str | None = None) -> None:
        super().__init__(message)
        self.bridge, self.summary = bridge, summary


class DuplicateBridgeError(StoreError):
    """A bridge with that name already exists."""


class StoreNotFoundError(StoreError):
    """A reading command named a SQLite database file that does not exist.

    ``default_location``: the file is the default database (no URL given and no
    ``$PEDSENSE_DB_URL``), i.e. nothing has been stored on this machine yet.
    """

    def __init__(self, message: str, *, default_location: bool = False) -> None:
        super().__init__(message)
        self.default_location = default_location


class StoreConnectionError(StoreError):
    """The database URL is malformed, its driver is missing, or the server is unreachable."""


class SchemaVersionError(StoreError):
    """The database schema is newer than this pedsense, or was not created by pedsense."""
