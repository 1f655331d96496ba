"""pedsense.store: a database of bridges, recordings, peaks and consensus results.

SQLAlchemy 2 (a SQLite file by default, PostgreSQL or any SQLAlchemy URL),
schema versioned with Alembic migrations shipped in this package, and a
content-addressed folder that keeps every raw file unchanged.

Typical use::

    from datetime import UTC, datetime
    from pedsense.store import Store, RecordingInfo, PeakRow

    t0 = datetime(2026, 4, 12, 7, 30, tzinfo=UTC)    # time-zone aware, or InputError
    with Store("sqlite:///monitor.db") as store:
        store.add_bridge("Millbrook", span_m=33.0)
        res = store.ingest("Millbrook", "crossing.csv",
                           info=RecordingInfo(start_time=t0, duration_s=22.0,
                                              sample_rate_hz=100.0, format="phyphox"),
                           peaks=[PeakRow(3.545, 0.02, snr=40.0, label="mode")])
        res.created          # False if that file was already stored for the bridge
        frame = store.peaks_frame("Millbrook")   # column arrays for aggregation

From an :class:`pedsense.signal.Identification`, ``pedsense.crowd.peak_records`` gives the
peak rows (``PeakRow(**record._asdict())``: its order is not ``PeakRow``'s), and ``pedsense.crowd.ingest_paths``
reads, identifies and stores whole folders of recordings (``pedsense ingest``). See
``docs/store.md`` and ``docs/python-api.md``.
"""

from pedsense.store.engine import default_data_dir, default_url
from pedsense.store.errors import (
    DuplicateBridgeError,
    SchemaVersionError,
    StoreConnectionError,
    StoreError,
    StoreNotFoundError,
    UnknownBridgeError,
)
from pedsense.store.migrate import alembic_config, head_revision
from pedsense.store.raw import RawStore, sha256_of
from pedsense.store.store import BridgeRef, Store, default_raw_dir
from pedsense.store.types import (
    Bridge,
    BridgeChange,
    ConsensusMode,
    ConsensusResult,
    IngestItem,
    IngestResult,
    PeakRow,
    PeaksFrame,
    RecordingInfo,
    RemovalResult,
    StoredRecording,
    TimeWindow,
)

__all__ = [
    "Bridge",
    "BridgeChange",
    "BridgeRef",
    "ConsensusMode",
    "ConsensusResult",
    "DuplicateBridgeError",
    "IngestItem",
    "IngestResult",
    "PeakRow",
    "PeaksFrame",
    "RawStore",
    "RecordingInfo",
    "RemovalResult",
    "SchemaVersionError",
    "Store",
    "StoreConnectionError",
    "StoreError",
    "StoreNotFoundError",
    "StoredRecording",
    "TimeWindow",
    "UnknownBridgeError",
    "alembic_config",
    "default_data_dir",
    "default_raw_dir",
    "default_url",
    "head_revision",
    "sha256_of",
]
