"""The :class:`Store`: bridges, recordings, peaks and consensus results in one database.

See ``docs/store.md`` for the design. In short:

* ``Store(url, raw_dir)`` opens (and on first use creates/migrates) the database.
* Every ingest call is one transaction; the raw file is written first, atomically,
  into the content-addressed folder, so no row ever points at a missing file.
* ``(bridge, sha256)`` is unique: ingesting the same file again for the same
  bridge is a no-op whose :class:`IngestResult` says ``created=False``. So is
  ``(bridge, signal_sha256)`` when the caller gives a hash of the decoded samples
  (:attr:`RecordingInfo.signal_sha256`): the same recording from another file (a CSV,
  and that CSV zipped) is stored once (``same_samples=True``).
* :meth:`Store.peaks_frame` is the fast column-wise read path for aggregation.

A ``Store`` holds a connection pool and may be shared by threads. After
``os.fork()`` (e.g. multiprocessing with the fork start method), open a new
``Store`` in the child instead of using the parent's.
"""

from __future__ import annotations

import json
import math
import os
import unicodedata
from bisect import bisect_left
from collections.abc import Callable, Iterable, Iterator, Sequence
from contextlib import contextmanager
from datetime import UTC, datetime
from operator import itemgetter
from pathlib import Path
from types import EllipsisType
from typing import Any, TypeVar

import numpy as np
import sqlalchemy as sa
from sqlalchemy.engine import URL

from pedsense.errors import InputError
from pedsense.model.limits import MASS_PER_LENGTH_RANGE_KGM, SPAN_RANGE_M, check_range
from pedsense.store import schema as S
from pedsense.store.engine import (
    WRITE,
    connection_error,
    default_data_dir,
    is_default_location,
    is_uri_filename,
    make_engine,
    parse_url,
    safe_url,
    sqlite_path,
)
from pedsense.store.errors import (
    DuplicateBridgeError,
    StoreError,
    StoreNotFoundError,
    UnknownBridgeError,
)
from pedsense.store.migrate import ensure_schema
from pedsense.store.raw import RawBlob, RawStore, sha256_of
from pedsense.store.types import (
    NAME_MAX,
    Bridge,
    BridgeChange,
    ConsensusMode,
    ConsensusResult,
    IngestItem,
    IngestResult,
    PeakRow,
    PeaksFrame,
    RawSource,
    RecordingInfo,
    RemovalResult,
    StoredRecording,
    TimeWindow,
    as_utc,
)

T = TypeVar("T")


#: A bridge given by name or as returned by the store.
BridgeRef = str | Bridge

#: Largest number of bound values in one ``IN (...)`` list.
_IN_CHUNK = 500
#: Largest recording id the schema holds (``recordings.id`` is a 32-bit integer on PostgreSQL).
MAX_RECORDING_ID = 2**31 - 1
#: Attempts for a write transaction that loses a race (unique violation, deadlock).
_MAX_ATTEMPTS = 5
#: PostgreSQL SQLSTATEs worth retrying: deadlock, serialization failure.
_RETRY_SQLSTATES = {"40P01", "40001"}


def utcnow() -> datetime:
    """Now, as an aware UTC datetime."""
    return datetime.now(UTC)


def default_raw_dir(url: URL) -> Path:
    """Where raw files go when ``raw_dir`` is not given.

    ``$PEDSENSE_RAW_DIR`` if set; for a SQLite file ``x/name.db``, the folder
    ``x/name-raw`` beside it; otherwise (a server, in memory, or a ``file:`` URI
    filename) ``<data dir>/raw``.
    """
    env = os.environ.get("PEDSENSE_RAW_DIR")
    if env:
        return Path(env).expanduser()
    path = sqlite_path(url)
    if path is not None and not is_uri_filename(url):
        return path.parent / f"{path.stem}-raw"
    # in memory, a server, or a file: URI (whose raw files have always lived here)
    return default_data_dir() / "raw"


def _bridge_name(bridge: BridgeRef) -> str:
    if isinstance(bridge, Bridge):
        return bridge.name
    if not isinstance(bridge, str):
        raise InputError(f"bridge must be a name or a Bridge, got {type(bridge).__name__}")
    return bridge.strip()


def _bridge_from_row(row: Any) -> Bridge:
    return Bridge(
        id=int(row.id),
        name=row.name,
        span_m=float(row.span_m),
        notes=row.notes,
        created_at=row.created_at,
        mass_per_length_kgm=(None if row.mass_per_length_kgm is None
                             else float(row.mass_per_length_kgm)),
    )


def _as_item(obj: Any, index: int) -> IngestItem:
    if isinstance(obj, IngestItem):
        item = obj
    elif isinstance(obj, tuple) and len(obj) in (2, 3):
        item = IngestItem(*obj)
    else:
        raise InputError(
            f"ingest item {index}: expected IngestItem(raw, info, peaks), got {type(obj).__name__}"
        )
    if not isinstance(item.info, RecordingInfo):
        raise InputError(f"ingest item {index}: info must be a RecordingInfo")
    peaks = tuple(item.peaks)
    for j, p in enumerate(peaks):
        if not isinstance(p, PeakRow):
            raise InputError(
                f"ingest item {index}: peak {j} must be a PeakRow, got {type(p).__name__}"
            )
    try:
        json.dumps(item.info.metadata, allow_nan=False)
    except (TypeError, ValueError) as exc:
        raise InputError(
            f"ingest item {index}: RecordingInfo.metadata is not JSON-serialisable ({exc})"
        ) from None
    return IngestItem(item.raw, item.info, peaks)


def _raw_name(raw: RawSource) -> str | None:
    """The file name of a raw source given by path (None for bytes)."""
    if isinstance(raw, bytes | bytearray | memoryview):
        return None
    return Path(raw).name[:500] or None


def _chunks(seq: Sequence[T], n: int) -> Iterator[Sequence[T]]:
    for i in range(0, len(seq), n):
        yield seq[i : i + n]


def _sqlstate(exc: BaseException) -> str | None:
    orig = getattr(exc, "orig", None)
    return getattr(orig, "sqlstate", None) or getattr(orig, "pgcode", None)


# --- the two inserts of an ingest; module-level so tests can inject failures between them ---


def _insert_recordings(conn: sa.Connection, rows: list[dict[str, Any]]) -> dict[str, int]:
    """Insert recording rows; return ``{sha256: id}`` of the inserted rows."""
    r = S.recordings
    if conn.dialect.insert_executemany_returning or len(rows) == 1:
        res = conn.execute(sa.insert(r).returning(r.c.sha256, r.c.id), rows)
        return {sha: int(i) for sha, i in res}
    conn.execute(sa.insert(r), rows)
    bridge_id = rows[0]["bridge_id"]
    out: dict[str, int] = {}
    shas = [row["sha256"] for row in rows]
    for chunk in _chunks(shas, _IN_CHUNK):
        q = sa.select(r.c.sha256, r.c.id).where(r.c.bridge_id == bridge_id, r.c.sha256.in_(chunk))
        out.update({sha: int(i) for sha, i in conn.execute(q)})
    return out


def _insert_peaks(conn: sa.Connection, rows: list[dict[str, Any]]) -> None:
    """Insert packed peak rows (one per recording)."""
    if rows:
        conn.execute(sa.insert(S.peaks), rows)


def check_bridge_name(name: Any) -> str:
    """A bridge name, stripped, or :class:`InputError`."""
    if not isinstance(name, str) or not name.strip():
        raise InputError("bridge name must be a non-empty string")
    name = name.strip()
    if len(name) > NAME_MAX:
        raise InputError(f"bridge name is {len(name)} characters long; at most {NAME_MAX}")
    if any(unicodedata.category(ch) == "Cc" for ch in name):
        raise InputError(f"bridge name {name!r} contains a control character (a line break?)")
    return name


def check_bridge_span(span_m: Any) -> float:
    """A bridge's span (m) as a float, or :class:`InputError`."""
    try:
        span = float(span_m)
    except (TypeError, ValueError):
        raise InputError(f"bridge span must be a number of metres, got {span_m!r}") from None
    if not math.isfinite(span) or span <= 0:
        raise InputError(f"bridge span must be a positive number of metres, got {span_m!r}")
    return check_range("bridge span", span, SPAN_RANGE_M, "m")


def check_bridge_notes(notes: Any) -> str:
    """A bridge's notes (a string), or :class:`InputError`."""
    if not isinstance(notes, str):
        raise InputError("bridge notes must be a string")
    return notes


def check_bridge_fields(name: Any, span_m: Any, notes: Any = "") -> tuple[str, float]:
    """The stripped name and the span of a new bridge, or :class:`InputError` (what
    :meth:`Store.add_bridge` accepts; callable before any database is opened)."""
    name = check_bridge_name(name)
    span = check_bridge_span(span_m)
    check_bridge_notes(notes)
    return name, span


def check_mass_per_length(mass_per_length_kgm: Any) -> float | None:
    """A bridge's mass per length (kg/m) as a float, ``None`` kept, or :class:`InputError`."""
    if mass_per_length_kgm is None:
        return None
    try:
        m = float(mass_per_length_kgm)
    except (TypeError, ValueError):
        raise InputError(f"bridge mass per length must be a number of kg/m, got "
                         f"{mass_per_length_kgm!r}") from None
    if not math.isfinite(m) or m <= 0:
        raise InputError(f"bridge mass per length must be a positive number of kg/m, got "
                         f"{mass_per_length_kgm!r}")
    return check_range("bridge mass per length", m, MASS_PER_LENGTH_RANGE_KGM, "kg/m")


class Store:
    """Database of bridges, recordings, peaks and consensus results, plus the raw-file folder.

    Parameters
    ----------
    url
        Any SQLAlchemy URL; ``None`` means ``$PEDSENSE_DB_URL`` or a SQLite file
        ``pedsense.db`` in the data folder (``$PEDSENSE_DATA_DIR``, else
        ``~/.local/share/pedsense``). ``postgresql://`` uses psycopg 3.
    raw_dir
        Content-addressed folder for raw files; default: see :func:`default_raw_dir`.
        Every process writing to one database must use the same raw folder.
    durable
        fsync raw files before the database commit (default True). Turn off only
        for throw-away stores (tests, benchmarks).
    create
        Create a SQLite database file that does not exist yet (default True).
        With False a missing (or 0-byte) file raises :class:`StoreNotFoundError`
        and nothing is created: reading commands use it, so a mistyped path is an
        error, not a new empty database. ``file:`` URIs (``?uri=true``) are
        checked by their path.

    Raises
    ------
    StoreNotFoundError
        ``create=False`` and the SQLite file does not exist (or is empty).
    StoreConnectionError
        Malformed URL, missing driver, or unreachable server.
    SchemaVersionError
        The database was made by a newer pedsense (or not by pedsense).
    """

    def __init__(
        self,
        url: str | URL | None = None,
        raw_dir: str | os.PathLike[str] | None = None,
        *,
        durable: bool = True,
        create: bool = True,
    ) -> None:
        self.url: URL = parse_url(url)
        path = sqlite_path(self.url)
        if not create and path is not None:
            why = None
            if not path.is_file():
                why = " (it is a folder)" if path.is_dir() else ""
            elif path.stat().st_size == 0:
                why = " (an empty file)"  # SQLite would turn it into a new database
            if why is not None:
                raise StoreNotFoundError(f"no pedsense database at {path}{why}",
                                         default_location=is_default_location(url))
        new_file = path is not None and not path.exists()
        self.engine = make_engine(self.url)
        try:
            with self.engine.connect() as conn:
                conn.exec_driver_sql("SELECT 1")
        except sa.exc.DBAPIError as exc:
            self.engine.dispose()
            raise connection_error(self.url, exc) from None
        try:
            self.schema_revision: str = ensure_schema(self.engine)
        except sa.exc.DBAPIError as exc:  # locked, full, corrupt: one line, not a traceback
            self.engine.dispose()
            if new_file:  # a database this call began (a full disk): leave no half-made file
                _remove_if_tableless(path)
            raise self._db_error(exc) from exc
        except BaseException:
            self.engine.dispose()
            raise
        self.raw = RawStore(
            raw_dir if raw_dir is not None else default_raw_dir(self.url), durable=durable
        )

    # --- lifecycle ---------------------------------------------------------------

    def close(self) -> None:
        """Close all pooled connections. The store must not be used afterwards."""
        self.engine.dispose()

    def __enter__(self) -> Store:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def __repr__(self) -> str:
        return f"Store({safe_url(self.url)!r}, raw_dir={str(self.raw.root)!r})"

    @property
    def backend(self) -> str:
        """Dialect name: ``"sqlite"``, ``"postgresql"``, ..."""
        return self.engine.dialect.name

    @contextmanager
    def _write(self) -> Iterator[sa.Connection]:
        """One write transaction (``BEGIN IMMEDIATE`` on SQLite); commits on success."""
        with self.engine.connect() as conn:
            conn = conn.execution_options(**{WRITE: True})
            with conn.begin():
                yield conn

    @contextmanager
    def _read(self) -> Iterator[sa.Connection]:
        """A connection for reading; the database's own errors become a :class:`StoreError`."""
        try:
            with self.engine.connect() as conn:
                yield conn
        except sa.exc.DBAPIError as exc:
            raise self._db_error(exc) from exc

    def _db_error(self, exc: sa.exc.DBAPIError) -> StoreError:
        """The one-line error for a database that failed under a request (locked by another
        process past the busy timeout, a full disk, a corrupt file)."""
        hint = ""
        if "locked" in str(getattr(exc, "orig", exc)).lower():
            hint = " (another process is writing to it; try again when it has finished)"
        return StoreError(f"database error on {safe_url(self.url)}: {_first_line(exc)}{hint}")

    def _retrying(self, fn: Callable[[sa.Connection], T]) -> T:
        """Run ``fn`` in a write transaction, retrying transient PostgreSQL conflicts."""
        for attempt in range(_MAX_ATTEMPTS):
            try:
                with self._write() as conn:
                    return fn(conn)
            except sa.exc.OperationalError as exc:
                if _sqlstate(exc) in _RETRY_SQLSTATES and attempt + 1 < _MAX_ATTEMPTS:
                    continue
                raise self._db_error(exc) from exc
            except (sa.exc.IntegrityError, sa.exc.DataError):
                raise  # a unique race or a refused value: _ingest_with_race_retry handles them
            except sa.exc.DBAPIError as exc:  # a corrupt file, ...
                raise self._db_error(exc) from exc
        raise AssertionError("unreachable")  # pragma: no cover

    # --- bridges -----------------------------------------------------------------

    def add_bridge(self, name: str, span_m: float, notes: str = "",
                   mass_per_length_kgm: float | None = None) -> Bridge:
        """Add a bridge and return it (``mass_per_length_kgm``: the deck's, if known).

        Raises
        ------
        DuplicateBridgeError
            If a bridge of that name exists.
        InputError
            Empty or too long name, span or mass per length not a positive finite number.
        """
        name, span = check_bridge_fields(name, span_m, notes)
        mass = check_mass_per_length(mass_per_length_kgm)
        b = S.bridges

        def tx(conn: sa.Connection) -> Bridge:
            if conn.execute(sa.select(b.c.id).where(b.c.name == name)).first() is not None:
                raise DuplicateBridgeError(f"bridge {name!r} already exists")
            # names differing only in case are one bridge to a person typing them (compared
            # in Python: SQLite's lower() folds ASCII only)
            folded = name.casefold()
            for (other,) in conn.execute(sa.select(b.c.name)):
                if other.casefold() == folded:
                    raise DuplicateBridgeError(f"bridge {name!r} already exists as {other!r}")
            row = conn.execute(
                sa.insert(b)
                .values(name=name, span_m=span, notes=notes, created_at=utcnow(),
                        mass_per_length_kgm=mass)
                .returning(b)
            ).one()
            return _bridge_from_row(row)

        try:
            return self._retrying(tx)
        except sa.exc.IntegrityError:
            raise DuplicateBridgeError(f"bridge {name!r} already exists") from None

    def get_bridge(self, name: BridgeRef) -> Bridge:
        """The bridge of that name.

        Raises
        ------
        UnknownBridgeError
            Naming the bridge and the ones that exist, and saying to add it with
            :meth:`add_bridge`. Every method given an unknown bridge raises it so; its
            ``bridge`` attribute is the name asked for and ``summary`` the message without
            that advice (for a caller, such as the CLI, with its own way to add a bridge).
        """
        with self._read() as conn:
            return self._get_bridge(conn, name)

    def _get_bridge(self, conn: sa.Connection, bridge: BridgeRef) -> Bridge:
        name = _bridge_name(bridge)
        b = S.bridges
        row = conn.execute(sa.select(b).where(b.c.name == name)).first()
        if row is None and isinstance(name, str):
            # names are unique regardless of case (add_bridge): "footbridge" finds "Footbridge"
            folded = name.strip().casefold()
            for r in conn.execute(sa.select(b)):
                if r.name.casefold() == folded:
                    row = r
                    break
        if row is None:
            known = [r[0] for r in conn.execute(sa.select(b.c.name).order_by(b.c.name).limit(11))]
            hint = (
                f"known: {', '.join(known[:10])}{', ...' if len(known) > 10 else ''}"
                if known
                else "no bridges yet"
            )
            summary = f"unknown bridge {name!r} ({hint})"
            raise UnknownBridgeError(f"{summary}; add it with add_bridge({name!r}, span_m=...)",
                                     bridge=name, summary=summary)
        return _bridge_from_row(row)

    def set_bridge_mass(self, name: BridgeRef, mass_per_length_kgm: float | None) -> Bridge:
        """Set (or, with ``None``, forget) a bridge's deck mass per length; return the bridge.

        Raises
        ------
        UnknownBridgeError, InputError
            No such bridge; a mass that is not a positive finite number.
        """
        return self.update_bridge(name, mass_per_length_kgm=mass_per_length_kgm)

    def update_bridge(self, name: BridgeRef, *, new_name: str | None = None,
                      span_m: float | None = None, notes: str | None = None,
                      mass_per_length_kgm: float | None | EllipsisType = ...) -> Bridge:
        """Change a bridge's name, span, notes or deck mass per length (one transaction);
        what is not given stays. ``mass_per_length_kgm=None`` forgets the mass (``...``, the
        default, keeps it). Returns the bridge as changed (:meth:`change_bridge` also returns
        it as it was).

        A new span changes what later ingests pass to identification and the modal mass the
        consensus derives from a mass per length; peaks stored before were identified with
        the old span and are not redone.

        Raises
        ------
        UnknownBridgeError, DuplicateBridgeError, InputError
            No such bridge; the new name is another bridge's (regardless of case); a bad value.
        """
        return self.change_bridge(name, new_name=new_name, span_m=span_m, notes=notes,
                                  mass_per_length_kgm=mass_per_length_kgm).after

    def change_bridge(self, name: BridgeRef, *, new_name: str | None = None,
                      span_m: float | None = None, notes: str | None = None,
                      mass_per_length_kgm: float | None | EllipsisType = ...) -> BridgeChange:
        """:meth:`update_bridge`, returning the bridge as it was just before the change and
        as changed, both read in the change's own transaction (the bridge's row locked on
        PostgreSQL, the database on SQLite): "span 34 m (was 33 m)" is then what this change
        did, even with another process changing the bridge meanwhile.

        Raises
        ------
        UnknownBridgeError, DuplicateBridgeError, InputError
            As :meth:`update_bridge`.
        """
        values: dict[str, Any] = {}
        if new_name is not None:
            values["name"] = check_bridge_name(new_name)
        if span_m is not None:
            values["span_m"] = check_bridge_span(span_m)
        if notes is not None:
            values["notes"] = check_bridge_notes(notes)
        if mass_per_length_kgm is not ...:
            values["mass_per_length_kgm"] = check_mass_per_length(mass_per_length_kgm)
        b = S.bridges

        def tx(conn: sa.Connection) -> BridgeChange:
            found = self._get_bridge(conn, name)
            # the row as this transaction changes it: another writer waits (PostgreSQL's
            # FOR UPDATE; SQLite's BEGIN IMMEDIATE already excludes every other writer)
            bridge = _bridge_from_row(conn.execute(
                sa.select(b).where(b.c.id == found.id).with_for_update()).one())
            if "name" in values:
                folded = values["name"].casefold()
                for (bid, other) in conn.execute(sa.select(b.c.id, b.c.name)):
                    if bid != bridge.id and other.casefold() == folded:
                        raise DuplicateBridgeError(f"bridge {values['name']!r} already exists"
                                                   + ("" if other == values["name"]
                                                      else f" as {other!r}"))
            if values:
                conn.execute(sa.update(b).where(b.c.id == bridge.id).values(**values))
            return BridgeChange(bridge, _bridge_from_row(
                conn.execute(sa.select(b).where(b.c.id == bridge.id)).one()))

        try:
            return self._retrying(tx)
        except sa.exc.IntegrityError:
            raise DuplicateBridgeError(f"bridge {values.get('name')!r} already exists") from None

    def remove_bridge(self, name: BridgeRef, *, with_recordings: bool = False) -> int:
        """Remove a bridge (one transaction); returns how many recordings went with it.

        A bridge with recordings is removed only with ``with_recordings=True``
        (:class:`InputError` otherwise, saying how many it has); their peaks and the
        bridge's saved consensus windows go too. Raw files stay in the raw folder
        (:meth:`gc_raw` removes those no recording refers to any more).
        """
        b, r, cw = S.bridges, S.recordings, S.consensus_windows

        def tx(conn: sa.Connection) -> int:
            bridge = self._get_bridge(conn, name)
            n = int(conn.execute(sa.select(sa.func.count()).select_from(r)
                                 .where(r.c.bridge_id == bridge.id)).scalar_one())
            if n and not with_recordings:
                raise InputError(f"bridge {bridge.name!r} has {n} recording(s); nothing removed "
                                 "(remove them with it, or first on their own)")
            self._delete_rows(
                conn, [int(i) for (i,) in conn.execute(sa.select(r.c.id)
                                                       .where(r.c.bridge_id == bridge.id))],
                [int(i) for (i,) in conn.execute(sa.select(cw.c.id)
                                                 .where(cw.c.bridge_id == bridge.id))])
            conn.execute(sa.delete(b).where(b.c.id == bridge.id))
            return n

        return self._retrying(tx)

    @staticmethod
    def _delete_rows(conn: sa.Connection, recording_ids: Sequence[int],
                     window_ids: Sequence[int]) -> None:
        """Delete saved consensus windows (their modes first) and recordings (their peaks
        first), in chunks of ids."""
        cw, cm, r = S.consensus_windows, S.consensus_modes, S.recordings
        for chunk in _chunks(list(window_ids), _IN_CHUNK):
            conn.execute(sa.delete(cm).where(cm.c.window_id.in_(chunk)))
            conn.execute(sa.delete(cw).where(cw.c.id.in_(chunk)))
        for chunk in _chunks(list(recording_ids), _IN_CHUNK):
            conn.execute(sa.delete(S.peaks).where(S.peaks.c.recording_id.in_(chunk)))
            conn.execute(sa.delete(r).where(r.c.id.in_(chunk)))

    def list_bridges(self) -> list[Bridge]:
        """All bridges, by name."""
        b = S.bridges
        with self._read() as conn:
            return [_bridge_from_row(r) for r in conn.execute(sa.select(b).order_by(b.c.name))]

    # --- ingest ------------------------------------------------------------------

    def ingest(
        self,
        bridge: BridgeRef,
        raw: RawSource,
        *,
        info: RecordingInfo,
        peaks: Sequence[PeakRow] = (),
    ) -> IngestResult:
        """Store one recording: its raw file (path or bytes), what is known about it, its peaks.

        One transaction: either the recording and all its peaks are stored, or
        nothing is. If the same file (same SHA-256), or a recording with the same
        ``info.signal_sha256``, is already stored for this bridge, nothing changes and the
        result has ``created=False``.

        Raises
        ------
        UnknownBridgeError
            Before anything is written.
        InputError / StoreError
            Bad arguments, unreadable raw file, database failure (nothing stored).
        """
        return self.ingest_many(bridge, [IngestItem(raw, info, peaks)])[0]

    def ingest_many(
        self, bridge: BridgeRef, items: Iterable[IngestItem | tuple[Any, ...]]
    ) -> list[IngestResult]:
        """Store many recordings of one bridge in ONE transaction (bulk inserts).

        ``items`` are :class:`IngestItem` (or ``(raw, info, peaks)`` tuples). All
        new recordings are stored, or none (on any error). Files already stored
        for the bridge, and repeats within ``items``, are no-ops
        (``created=False``, the id of the stored one); so are recordings whose
        ``info.signal_sha256`` is stored for the bridge or comes earlier in ``items``
        (``same_samples=True`` when their file differs; their file is not kept in the raw
        folder). Results come in input
        order. For progress reporting over thousands of files, call it per
        chunk of a few hundred: each call is its own transaction.
        """
        checked = [_as_item(obj, i) for i, obj in enumerate(items)]
        if not checked:
            return []
        sigs = [it.info.signal_sha256 for it in checked]
        with self._read() as conn:
            bridge_row = self._get_bridge(conn, bridge)
            stored_sig = self._existing_signals(conn, bridge_row.id,
                                                sorted({s for s in sigs if s is not None}))
        first_sig: dict[str, int] = {}
        for i, sig in enumerate(sigs):
            if sig is not None:
                first_sig.setdefault(sig, i)
        # Items whose samples are stored already, or come earlier in this call, are no-ops:
        # hash their files, but do not store them.
        sig_dup = [sig is not None and (sig in stored_sig or first_sig[sig] != i)
                   for i, sig in enumerate(sigs)]
        blobs: list[RawBlob | None] = [
            None if dup else self.raw.put(it.raw) for it, dup in zip(checked, sig_dup, strict=True)
        ]
        first: dict[str, int] = {}
        for i, blob in enumerate(blobs):
            if blob is not None:
                first.setdefault(blob.sha256, i)
        # Sorted by hash: concurrent bulk ingests take index locks in the same
        # order on PostgreSQL, so they cannot deadlock each other.
        unique = sorted(first)
        now = utcnow()

        seen = {"stored": -1}

        def tx(conn: sa.Connection) -> dict[str, tuple[int, bool, bool]]:
            existing = self._existing_ids(conn, bridge_row.id, unique)
            new = [sha for sha in unique if sha not in existing]
            out = {sha: (rid, False, False) for sha, rid in existing.items()}
            # samples stored from another file since the check above (another process)
            raced = self._existing_signals(conn, bridge_row.id,
                                           sorted({sigs[first[sha]] for sha in new} - {None}))
            for sha in new:
                sig = sigs[first[sha]]
                if sig in raced:
                    out[sha] = (raced[sig][0], False, True)
            new = [sha for sha in new if sigs[first[sha]] not in raced]
            seen["stored"] = len(unique) - len(new)  # what this attempt found stored
            if not new:
                return out
            rec_rows = []
            for sha in new:
                i = first[sha]
                info = checked[i].info
                blob = blobs[i]
                assert blob is not None
                rec_rows.append(
                    {
                        "bridge_id": bridge_row.id,
                        "sha256": sha,
                        "signal_sha256": info.signal_sha256,
                        "source_name": info.source_name or _raw_name(checked[i].raw),
                        "format": info.format,
                        "device": info.device,
                        "start_time": info.start_time,
                        "duration_s": info.duration_s,
                        "sample_rate_hz": info.sample_rate_hz,
                        "activity": info.activity,
                        "pedestrian_mass_kg": info.pedestrian_mass_kg,
                        "ingested_at": now,
                        "raw_path": blob.relpath,
                        "size_bytes": blob.size_bytes,
                        "metadata": info.metadata,
                    }
                )
            ids = _insert_recordings(conn, rec_rows)
            if set(ids) != set(new):
                raise StoreError("database did not return the ids of the inserted recordings")
            peak_rows = []
            for sha in new:
                row = S.pack_peaks(checked[first[sha]].peaks)
                row["recording_id"] = ids[sha]
                peak_rows.append(row)
            _insert_peaks(conn, peak_rows)
            out.update({sha: (ids[sha], True, False) for sha in new})
            return out

        outcome = self._ingest_with_race_retry(
            bridge_row.id, {sha: sigs[first[sha]] for sha in unique}, tx, seen)
        results: list[IngestResult] = []
        for i, blob in enumerate(blobs):
            if blob is not None:
                rid, created, same = outcome[blob.sha256]
                results.append(IngestResult(rid, created and first[blob.sha256] == i,
                                            blob.sha256, same))
                continue
            sig = sigs[i]
            assert sig is not None
            try:
                sha = sha256_of(checked[i].raw)
            except OSError as exc:
                raise StoreError(f"cannot read raw file {checked[i].raw}: "
                                 f"{exc.strerror or exc}") from None
            if sig in stored_sig:
                rid, stored_sha = stored_sig[sig]
            else:  # the same samples come earlier in this call
                earlier = results[first_sig[sig]]
                rid, stored_sha = earlier.recording_id, earlier.sha256
            results.append(IngestResult(rid, False, sha, sha != stored_sha))
        return results

    def _ingest_with_race_retry(
        self,
        bridge_id: int,
        sig_of: dict[str, str | None],
        tx: Callable[[sa.Connection], dict[str, tuple[int, bool, bool]]],
        seen: dict[str, int],
    ) -> dict[str, tuple[int, bool, bool]]:
        """Run an ingest transaction; if it lost a unique race to another process, redo it.

        ``sig_of`` maps the call's file hashes to their sample hashes; ``tx`` puts into
        ``seen["stored"]`` how many of those files it found stored (by file or samples). A
        unique violation is a lost race when more of them are stored now than the transaction
        saw: another process committed one meanwhile. The redo sees those rows and turns
        them into no-ops. Each lost race accounts for one more file, so there can be at most
        ``len(sig_of)`` in a row (with two processes ingesting overlapping folders, five
        attempts were sometimes too few); any other unique violation is reported at once as a
        StoreError.
        """
        shas = sorted(sig_of)
        sigs = sorted({s for s in sig_of.values() if s is not None})
        attempts = max(_MAX_ATTEMPTS, len(shas) + 1)
        for attempt in range(attempts):
            seen["stored"] = -1
            try:
                return self._retrying(tx)
            except sa.exc.IntegrityError as exc:
                with self._read() as conn:
                    by_file = self._existing_ids(conn, bridge_id, shas)
                    by_samples = self._existing_signals(conn, bridge_id, sigs)
                stored = sum(1 for sha in shas
                             if sha in by_file or sig_of[sha] in by_samples)
                if stored <= seen["stored"] or seen["stored"] < 0 or attempt + 1 == attempts:
                    raise StoreError(
                        f"database refused the ingest (nothing stored): {_first_line(exc)}"
                    ) from exc
            except sa.exc.StatementError as exc:
                raise StoreError(
                    f"database refused the ingest (nothing stored): {_first_line(exc)}"
                ) from exc
        raise AssertionError("unreachable")  # pragma: no cover

    def stored_file_ids(self, bridge: BridgeRef, sha256s: Iterable[str]) -> dict[str, int]:
        """``{sha256: recording id}`` of the files among ``sha256s`` (hex SHA-256 of a raw
        file's bytes, :func:`pedsense.store.raw.sha256_of`) already stored for ``bridge``.

        One query per few hundred hashes; lets a caller skip reading and identifying files
        that :meth:`ingest_many` would find stored anyway."""
        shas = sorted({str(s) for s in sha256s})
        with self._read() as conn:
            bid = self._get_bridge(conn, bridge).id
            return self._existing_ids(conn, bid, shas)

    @staticmethod
    def _existing_ids(conn: sa.Connection, bridge_id: int, shas: Sequence[str]) -> dict[str, int]:
        r = S.recordings
        out: dict[str, int] = {}
        for chunk in _chunks(shas, _IN_CHUNK):
            q = sa.select(r.c.sha256, r.c.id).where(
                r.c.bridge_id == bridge_id, r.c.sha256.in_(chunk)
            )
            out.update({sha: int(i) for sha, i in conn.execute(q)})
        return out

    @staticmethod
    def _existing_signals(
        conn: sa.Connection, bridge_id: int, sigs: Sequence[str]
    ) -> dict[str, tuple[int, str]]:
        """``{signal_sha256: (recording id, file sha256)}`` of the bridge's stored recordings
        with one of these sample hashes."""
        r = S.recordings
        out: dict[str, tuple[int, str]] = {}
        for chunk in _chunks(sigs, _IN_CHUNK):
            q = sa.select(r.c.signal_sha256, r.c.id, r.c.sha256).where(
                r.c.bridge_id == bridge_id, r.c.signal_sha256.in_(chunk)
            )
            out.update({sig: (int(i), sha) for sig, i, sha in conn.execute(q)})
        return out

    # --- reading recordings --------------------------------------------------------

    @staticmethod
    def _time_filter(
        col: sa.ColumnElement[Any], since: datetime | None, until: datetime | None
    ) -> list[sa.ColumnElement[bool]]:
        cond = []
        if since is not None:
            cond.append(col >= as_utc(since, "since"))
        if until is not None:
            cond.append(col < as_utc(until, "until"))
        return cond

    def recording_count(
        self, bridge: BridgeRef, since: datetime | None = None, until: datetime | None = None
    ) -> int:
        """Number of recordings of a bridge that started in ``[since, until)``."""
        r = S.recordings
        with self._read() as conn:
            bid = self._get_bridge(conn, bridge).id
            q = (
                sa.select(sa.func.count())
                .select_from(r)
                .where(r.c.bridge_id == bid, *self._time_filter(r.c.start_time, since, until))
            )
            return int(conn.execute(q).scalar_one())

    def start_time_sources(
        self, bridge: BridgeRef, since: datetime | None = None, until: datetime | None = None
    ) -> dict[str, int]:
        """How many recordings of a bridge started in ``[since, until)``, by where their start
        time came from: ``metadata["start_time_source"]`` (``pedsense ingest`` writes
        ``"recording"``, ``"file modification time"``, ``"zip member modification time"`` or
        ``"zip member modification time (no time zone)"``: :mod:`pedsense.crowd.start_times`),
        ``"unknown"`` where it is not stated.

        One grouped query on the JSON metadata (no rows are loaded)."""
        r = S.recordings
        source = r.c.metadata["start_time_source"].as_string()
        with self._read() as conn:
            bid = self._get_bridge(conn, bridge).id
            q = (
                sa.select(source, sa.func.count())
                .where(r.c.bridge_id == bid, *self._time_filter(r.c.start_time, since, until))
                .group_by(source)
            )
            out: dict[str, int] = {}
            for name, n in conn.execute(q):
                key = "unknown" if name is None or name == "" else str(name)
                out[key] = out.get(key, 0) + int(n)
        return dict(sorted(out.items()))

    def recordings(
        self, bridge: BridgeRef, since: datetime | None = None, until: datetime | None = None
    ) -> list[StoredRecording]:
        """Recordings of a bridge that started in ``[since, until)``, by start time then id."""
        r = S.recordings
        with self._read() as conn:
            b = self._get_bridge(conn, bridge)
            q = (
                sa.select(r)
                .where(r.c.bridge_id == b.id, *self._time_filter(r.c.start_time, since, until))
                .order_by(r.c.start_time, r.c.id)
            )
            return [self._stored(row, b.name) for row in conn.execute(q)]

    def get_recording(self, recording_id: int) -> StoredRecording:
        """One recording by id (InputError if there is none)."""
        r, b = S.recordings, S.bridges
        with self._read() as conn:
            row = conn.execute(
                sa.select(r, b.c.name.label("bridge_name"))
                .join(b, b.c.id == r.c.bridge_id)
                .where(r.c.id == int(recording_id))
            ).first()
        if row is None:
            raise InputError(f"no recording with id {recording_id}")
        return self._stored(row, row.bridge_name)

    def _stored(self, row: Any, bridge_name: str) -> StoredRecording:
        m = row._mapping
        return StoredRecording(
            id=int(m["id"]),
            bridge=bridge_name,
            sha256=m["sha256"],
            source_name=m["source_name"],
            format=m["format"],
            device=m["device"],
            start_time=m["start_time"],
            duration_s=float(m["duration_s"]),
            sample_rate_hz=float(m["sample_rate_hz"]),
            activity=m["activity"],
            pedestrian_mass_kg=m["pedestrian_mass_kg"],
            ingested_at=m["ingested_at"],
            raw_relpath=m["raw_path"],
            raw_path=self.raw.root / m["raw_path"],
            size_bytes=int(m["size_bytes"]),
            metadata=dict(m["metadata"]),
            signal_sha256=m["signal_sha256"],
        )

    def recording_ids(self, bridge: BridgeRef, low: int = 1,
                      high: int = MAX_RECORDING_ID) -> list[int]:
        """Ids of the bridge's recordings in ``[low, high]``, ascending (ids are shared by all
        bridges, so a bridge's own need not be consecutive)."""
        r = S.recordings
        low, high = max(int(low), 1), min(int(high), MAX_RECORDING_ID)
        with self._read() as conn:
            bid = self._get_bridge(conn, bridge).id
            if high < low:
                return []
            q = (sa.select(r.c.id).where(r.c.bridge_id == bid, r.c.id >= low, r.c.id <= high)
                 .order_by(r.c.id))
            return [int(i) for (i,) in conn.execute(q)]

    def remove_recordings(self, bridge: BridgeRef, recording_ids: Iterable[int], *,
                          dry_run: bool = False) -> RemovalResult:
        """Remove recordings of ``bridge`` (by id) and their peaks, in one transaction.

        For undoing an ingest into the wrong bridge, or dropping recordings found bad. Every
        id must be a recording of this bridge, or nothing is removed (:class:`InputError`
        naming the first that is not). Saved consensus windows of the bridge whose time span
        holds a removed recording's start time are removed too (they were computed with it;
        ``bridge status --save`` computes them again). The raw files stay in the raw folder
        (the same file may be kept for another bridge); :meth:`gc_raw` removes those no
        recording refers to any more. ``dry_run``: check and report, remove nothing.
        """
        ids: list[int] = []
        for v in recording_ids:
            if isinstance(v, bool) or not isinstance(v, int | np.integer) or v < 1:
                raise InputError(f"recording ids must be positive whole numbers, got {v!r}")
            if v > MAX_RECORDING_ID:  # the column is a 32-bit integer on PostgreSQL
                raise InputError(f"no recording with id {v}; nothing removed")
            ids.append(int(v))
        ids = sorted(set(ids))
        if not ids:
            raise InputError("no recording ids given: nothing to remove")
        r, br, cw = S.recordings, S.bridges, S.consensus_windows

        def tx(conn: sa.Connection) -> RemovalResult:
            b = self._get_bridge(conn, bridge)
            found: dict[int, Any] = {}
            for chunk in _chunks(ids, _IN_CHUNK):
                q = (sa.select(r, br.c.name.label("bridge_name"))
                     .join(br, br.c.id == r.c.bridge_id).where(r.c.id.in_(chunk)))
                found.update({int(row.id): row for row in conn.execute(q)})
            for i in ids:
                if i not in found:
                    raise InputError(f"no recording with id {i}; nothing removed")
                if found[i].bridge_id != b.id:
                    raise InputError(f"recording {i} is of bridge {found[i].bridge_name!r}, "
                                     f"not {b.name!r}; nothing removed")
            starts = sorted(found[i].start_time for i in ids)
            windows = conn.execute(sa.select(cw.c.id, cw.c.window_start, cw.c.window_end)
                                   .where(cw.c.bridge_id == b.id)).all()
            stale = [int(w.id) for w in windows
                     if bisect_left(starts, w.window_end) > bisect_left(starts, w.window_start)]
            result = RemovalResult(tuple(self._stored(found[i], b.name) for i in ids), len(stale))
            if dry_run:
                return result
            self._delete_rows(conn, ids, stale)
            return result

        if dry_run:
            with self._read() as conn:
                return tx(conn)
        return self._retrying(tx)

    def peaks(self, recording_id: int) -> list[PeakRow]:
        """The peaks of one recording, in the order they were ingested."""
        with self._read() as conn:
            row = conn.execute(
                sa.select(S.peaks).where(S.peaks.c.recording_id == int(recording_id))
            ).first()
            if row is None:
                exists = conn.execute(
                    sa.select(S.recordings.c.id).where(S.recordings.c.id == int(recording_id))
                ).first()
                if exists is None:
                    raise InputError(f"no recording with id {recording_id}")
                return []
        return S.unpack_peaks(row)

    def peaks_frame(
        self,
        bridge: BridgeRef,
        since: datetime | None = None,
        until: datetime | None = None,
        labels: Iterable[str] | None = None,
    ) -> PeaksFrame:
        """All peaks of a bridge's recordings started in ``[since, until)``, as column arrays.

        ``labels``: keep only peaks with one of these labels (recordings without
        such a peak still count in ``frame.recordings``). See :class:`PeaksFrame`.
        This is the bulk read path: two queries, no per-peak Python objects.
        """
        r, p = S.recordings, S.peaks
        with self._read() as conn:
            bid = self._get_bridge(conn, bridge).id
            cond = [r.c.bridge_id == bid, *self._time_filter(r.c.start_time, since, until)]
            dialect = conn.dialect.name
            if dialect == "sqlite":
                start_col: Any = sa.type_coerce(r.c.start_time, sa.String)
            elif dialect == "postgresql":
                start_col = sa.cast(sa.extract("epoch", r.c.start_time), sa.Double)
            else:
                start_col = r.c.start_time
            q = (
                sa.select(
                    r.c.id,
                    start_col,
                    sa.func.coalesce(p.c.n_peaks, 0),
                    p.c.frequency_hz,
                    p.c.amplitude,
                    p.c.snr,
                    p.c.uncertainty_hz,
                    p.c.labels,
                    r.c.activity,
                )
                .select_from(r.outerjoin(p, p.c.recording_id == r.c.id))
                .where(*cond)
            )
            # Sorted here, not with ORDER BY: SQLite would copy every wide row
            # into a temporary b-tree; the rows come nearly sorted anyway.
            rows = sorted(conn.execute(q).all(), key=itemgetter(0))
        return _frame_from_rows(rows, dialect, None if labels is None else set(labels))

    # --- consensus -----------------------------------------------------------------

    def save_consensus(
        self,
        bridge: BridgeRef,
        window: TimeWindow | tuple[datetime, datetime],
        modes: Sequence[ConsensusMode],
        *,
        scheme: str = "",
        n_recordings: int | None = None,
        params: dict[str, Any] | None = None,
        computed_at: datetime | None = None,
    ) -> ConsensusResult:
        """Store the consensus of a bridge over ``window`` (one transaction) and return it.

        ``modes`` are stored in ascending frequency. ``scheme`` names the
        windowing (e.g. ``"day"``, ``"week"``, ``"custom"``) so histories of
        different windowings can be kept apart. ``n_recordings`` defaults to
        the number of the bridge's recordings that started in the window.
        ``params``: JSON-serialisable settings of the computation.
        Re-saving a window keeps the earlier result (history); readers get the
        latest per window by default.
        """
        w = window if isinstance(window, TimeWindow) else TimeWindow(*window)
        for m in modes:
            if not isinstance(m, ConsensusMode):
                raise InputError(f"modes must be ConsensusMode objects, got {type(m).__name__}")
        ordered = tuple(sorted(modes, key=lambda m: m.frequency_hz))
        params = dict(params or {})
        try:
            json.dumps(params, allow_nan=False)
        except (TypeError, ValueError) as exc:
            raise InputError(f"consensus params are not JSON-serialisable ({exc})") from None
        if not isinstance(scheme, str) or len(scheme) > 40:
            raise InputError("consensus scheme must be a string of at most 40 characters")
        at = as_utc(computed_at, "computed_at") if computed_at is not None else utcnow()
        with self._read() as conn:
            b = self._get_bridge(conn, bridge)
        cw, cm, r = S.consensus_windows, S.consensus_modes, S.recordings

        def tx(conn: sa.Connection) -> ConsensusResult:
            n = n_recordings
            if n is None:
                n = conn.execute(
                    sa.select(sa.func.count())
                    .select_from(r)
                    .where(r.c.bridge_id == b.id, r.c.start_time >= w.start, r.c.start_time < w.end)
                ).scalar_one()
            wid = conn.execute(
                sa.insert(cw)
                .values(
                    bridge_id=b.id,
                    scheme=scheme,
                    window_start=w.start,
                    window_end=w.end,
                    computed_at=at,
                    n_recordings=int(n),
                    params=params,
                )
                .returning(cw.c.id)
            ).scalar_one()
            if ordered:
                conn.execute(
                    sa.insert(cm),
                    [
                        {
                            "window_id": wid,
                            "rank": k,
                            "frequency_hz": m.frequency_hz,
                            "ci_low_hz": m.ci_low_hz,
                            "ci_high_hz": m.ci_high_hz,
                            "spread_hz": m.spread_hz,
                            "support": m.support,
                            "recording_ids": list(m.recording_ids),
                        }
                        for k, m in enumerate(ordered)
                    ],
                )
            return ConsensusResult(int(wid), b.name, scheme, w, at, int(n), ordered, params)

        return self._retrying(tx)

    def consensus_history(
        self,
        bridge: BridgeRef,
        *,
        scheme: str | None = None,
        since: datetime | None = None,
        until: datetime | None = None,
        latest_only: bool = True,
    ) -> list[ConsensusResult]:
        """Stored consensus results of a bridge, by window start (then computation time).

        ``scheme``: only that windowing. ``since``/``until``: windows that start
        in ``[since, until)``. ``latest_only``: for a window saved several times,
        only its most recent computation.
        """
        cw, cm = S.consensus_windows, S.consensus_modes
        with self._read() as conn:
            b = self._get_bridge(conn, bridge)
            cond = [cw.c.bridge_id == b.id, *self._time_filter(cw.c.window_start, since, until)]
            if scheme is not None:
                cond.append(cw.c.scheme == scheme)
            wins = conn.execute(
                sa.select(cw).where(*cond).order_by(cw.c.window_start, cw.c.computed_at, cw.c.id)
            ).all()
            if latest_only:
                latest: dict[tuple[Any, ...], Any] = {}
                for w in wins:
                    latest[(w.scheme, w.window_start, w.window_end)] = w
                keep = {w.id for w in latest.values()}
                wins = [w for w in wins if w.id in keep]
            modes: dict[int, list[ConsensusMode]] = {w.id: [] for w in wins}
            ids = list(modes)
            for chunk in _chunks(ids, _IN_CHUNK):
                q = (
                    sa.select(cm)
                    .where(cm.c.window_id.in_(chunk))
                    .order_by(cm.c.window_id, cm.c.rank)
                )
                for m in conn.execute(q):
                    modes[m.window_id].append(
                        ConsensusMode(
                            m.frequency_hz,
                            m.ci_low_hz,
                            m.ci_high_hz,
                            m.spread_hz,
                            m.support,
                            tuple(m.recording_ids),
                        )
                    )
        return [
            ConsensusResult(
                id=int(w.id),
                bridge=b.name,
                scheme=w.scheme,
                window=TimeWindow(w.window_start, w.window_end),
                computed_at=w.computed_at,
                n_recordings=int(w.n_recordings),
                modes=tuple(modes[w.id]),
                params=dict(w.params),
            )
            for w in wins
        ]

    def latest_consensus(
        self, bridge: BridgeRef, *, scheme: str | None = None
    ) -> ConsensusResult | None:
        """The most recently computed consensus of a bridge (None if there is none)."""
        hist = self.consensus_history(bridge, scheme=scheme, latest_only=False)
        if not hist:
            return None
        return max(hist, key=lambda c: (c.computed_at, c.id))

    # --- raw-file housekeeping -------------------------------------------------------

    def _referenced_shas(self) -> set[str]:
        r = S.recordings
        with self._read() as conn:
            return {row[0] for row in conn.execute(sa.select(r.c.sha256).distinct())}

    def check_raw(self, *, deep: bool = False) -> list[str]:
        """Problems between database and raw folder, one line each (empty: consistent).

        Checks that every recording's raw file exists with the stored size;
        ``deep=True`` also re-hashes each file.
        """
        r = S.recordings
        problems = []
        with self._read() as conn:
            rows = conn.execute(sa.select(r.c.id, r.c.sha256, r.c.raw_path, r.c.size_bytes)).all()
        for rid, sha, rel, size in rows:
            path = self.raw.root / rel
            if not path.is_file():
                problems.append(f"recording {rid}: raw file {path} is missing")
            elif path.stat().st_size != size:
                problems.append(f"recording {rid}: raw file {path} has the wrong size")
            elif deep and sha256_of(path) != sha:
                problems.append(f"recording {rid}: raw file {path} does not match its SHA-256")
        return problems

    def gc_raw(self, *, min_age_s: float = 3600.0, dry_run: bool = False) -> list[Path]:
        """Remove raw files no recording refers to (orphans of failed ingests).

        Only files untouched for ``min_age_s`` seconds are removed, so ingests in
        flight (which refresh their file's mtime) are safe. Also removes stale
        temporary files. Returns the paths removed (or, with ``dry_run``, that
        would be).
        """
        victims = self.raw.orphans(self._referenced_shas(), min_age_s)
        victims += self.raw.stale_temp_files(min_age_s)
        if not dry_run:
            for p in victims:
                try:
                    p.unlink()
                except FileNotFoundError:
                    pass
        return victims


def _remove_if_tableless(path: Path) -> None:
    """Delete a SQLite file (and its -wal, -shm, -journal) that holds no table at all.

    Only what a failed first schema creation left: an empty file, or one page whose schema
    table has no row, with an empty write-ahead log. Read from the file's bytes (SQLite's file
    format: page size at offset 16, page 1's b-tree cell count at 103), because the failure
    (a full disk) can keep SQLite itself from opening it. Anything else is kept: another
    process may have given it tables meanwhile.
    """
    try:
        data = path.read_bytes()
        wal = Path(f"{path}-wal")
        wal_bytes = wal.stat().st_size if wal.exists() else 0
    except OSError:
        return
    if data:
        page = int.from_bytes(data[16:18], "big")
        page = 65536 if page == 1 else page
        if not (data[:16] == b"SQLite format 3\x00" and len(data) <= page and len(data) >= 105
                and int.from_bytes(data[103:105], "big") == 0):
            return
    if wal_bytes:
        return
    for suffix in ("", "-wal", "-shm", "-journal"):
        Path(f"{path}{suffix}").unlink(missing_ok=True)


def _first_line(exc: BaseException) -> str:
    orig = getattr(exc, "orig", None) or exc
    lines = str(orig).strip().splitlines()
    return lines[0] if lines else type(orig).__name__


_EMPTY_F = np.empty(0, dtype=np.float64)


def _to_datetime64(values: list[Any], dialect: str) -> np.ndarray:
    if not values:
        return np.empty(0, dtype="datetime64[us]")
    if dialect == "sqlite":
        return np.array(values, dtype="datetime64[us]")
    if dialect == "postgresql":
        sec = np.asarray(values, dtype=np.float64)
        return np.round(sec * 1e6).astype(np.int64).astype("datetime64[us]")
    return np.array(
        [v.astimezone(UTC).replace(tzinfo=None) for v in values], dtype="datetime64[us]"
    )


def _frame_from_rows(rows: Sequence[Any], dialect: str, labels: set[str] | None) -> PeaksFrame:
    """Assemble a PeaksFrame from (id, start, n, f, a, snr, u, labels, activity) rows."""
    if rows:
        ids_l, start_l, n_l, f_l, a_l, s_l, u_l, lab_l, act_l = zip(*rows, strict=True)
    else:
        ids_l = start_l = n_l = f_l = a_l = s_l = u_l = lab_l = act_l = ()
    rec_ids = np.asarray(ids_l, dtype=np.int64)
    rec_start = _to_datetime64(list(start_l), dialect)
    n = np.asarray(n_l, dtype=np.int64)

    def cat(col: tuple[Any, ...]) -> np.ndarray:
        parts = [c for c in col if c is not None]  # bytes-like; join copies once
        if not parts:
            return _EMPTY_F.copy()
        return np.frombuffer(b"".join(parts), dtype=S.PACKED_DTYPE).astype(np.float64)

    freq, amp, snr, unc = cat(f_l), cat(a_l), cat(s_l), cat(u_l)
    total = int(n.sum())
    lab_texts = [t for t in lab_l if t is not None]
    label_list = json.loads("[" + ",".join(t[1:-1] for t in lab_texts if t != "[]") + "]")
    if not (freq.size == amp.size == snr.size == unc.size == len(label_list) == total):
        raise StoreError("stored peaks are inconsistent (array lengths differ); run check_raw")
    label = np.array(label_list, dtype=np.str_) if label_list else np.empty(0, dtype="<U1")
    owner = np.repeat(np.arange(rec_ids.size), n)
    rank = (np.arange(total) - np.repeat(np.cumsum(n) - n, n)).astype(np.int32)
    if labels is not None:
        keep = np.isin(label, list(labels)) if total else np.zeros(0, dtype=bool)
        owner, rank, freq, amp, snr, unc, label = (
            x[keep] for x in (owner, rank, freq, amp, snr, unc, label)
        )
    return PeaksFrame(
        recording_id=rec_ids[owner],
        rank=rank,
        start_time=rec_start[owner],
        frequency_hz=freq,
        amplitude=amp,
        snr=snr,
        uncertainty_hz=unc,
        label=label,
        recordings=rec_ids,
        recording_start_time=rec_start,
        recording_activity=np.array(act_l, dtype=np.str_) if act_l else np.empty(0, dtype="<U1"),
    )
