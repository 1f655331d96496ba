"""The database schema (SQLAlchemy Core tables).

This module is the *model*; the migrations in ``migrations/versions`` are what
actually create and change a database. A test checks that migrating an empty
database to head gives exactly these tables. When you change a table here,
add a migration (see ``docs/store.md``).

Tables
------
``bridges``            one row per monitored bridge (``name`` unique).
``recordings``         one row per ingested raw file and bridge; ``(bridge_id, sha256)``
                       is unique, so the same file ingested twice for a bridge is a no-op;
                       so is ``(bridge_id, signal_sha256)``, a hash of the decoded samples
                       (NULL when not given), so the same samples from another file
                       (a CSV, and that CSV zipped) are stored once.
``peaks``              the picked peaks of each recording: one row per recording holding
                       its peaks as packed columns (see below).
``consensus_windows``  one row per consensus computation over a time window.
``consensus_modes``    the consensus frequencies of each window, keyed ``(window_id, rank)``.

Peaks are stored column-wise, one row per recording: ``frequency_hz``,
``amplitude``, ``snr`` and ``uncertainty_hz`` are little-endian float64 arrays
(``numpy.ndarray.tobytes()`` of dtype ``<f8``; NaN = unknown) of length
``n_peaks``, in the order the peaks were ingested (their *rank*); ``labels`` is a
JSON array of ``n_peaks`` strings. Loading 100 000 recordings x 10 peaks this way
takes ~0.5 s on SQLite, against 2-4 s for one row per peak (Python's per-row
fetch cost), which is what the aggregation read path needs.
:func:`pack_peaks` / :func:`unpack_peaks` convert.

All timestamps are stored in UTC (``TIMESTAMP WITH TIME ZONE`` on PostgreSQL,
ISO text on SQLite) and come back as aware UTC datetimes.
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from datetime import UTC, datetime
from typing import Any

import numpy as np
import sqlalchemy as sa
from sqlalchemy.dialects import postgresql
from sqlalchemy.engine import Dialect

from pedsense.store.types import (
    ACTIVITY_MAX,
    DEVICE_MAX,
    FORMAT_MAX,
    NAME_MAX,
    SOURCE_NAME_MAX,
    PeakRow,
)

#: dtype of the packed peak columns.
PACKED_DTYPE = np.dtype("<f8")


class UTCDateTime(sa.types.TypeDecorator[datetime]):
    """An aware datetime stored in UTC; naive values are refused."""

    impl = sa.DateTime(timezone=True)
    cache_ok = True

    def process_bind_param(self, value: datetime | None, dialect: Dialect) -> datetime | None:
        if value is None:
            return None
        if value.tzinfo is None or value.tzinfo.utcoffset(value) is None:
            raise ValueError(f"naive datetime {value!r}: the store needs aware datetimes")
        value = value.astimezone(UTC)
        if dialect.name == "sqlite":
            return value.replace(tzinfo=None)
        return value

    def process_result_value(self, value: Any, dialect: Dialect) -> datetime | None:
        if value is None:
            return None
        if value.tzinfo is None:
            return value.replace(tzinfo=UTC)
        return value.astimezone(UTC)


#: JSON everywhere, JSONB on PostgreSQL.
JSONType = sa.JSON().with_variant(postgresql.JSONB(), "postgresql")

metadata = sa.MetaData()

bridges = sa.Table(
    "bridges",
    metadata,
    sa.Column("id", sa.Integer, autoincrement=True, nullable=False),
    sa.Column("name", sa.String(NAME_MAX), nullable=False),
    sa.Column("span_m", sa.Double, nullable=False),
    sa.Column("notes", sa.Text, nullable=False),
    sa.Column("created_at", UTCDateTime, nullable=False),
    # optional (revision 0002): deck mass per length, kg/m, for the known-modal-mass consensus
    sa.Column("mass_per_length_kgm", sa.Double, nullable=True),
    sa.PrimaryKeyConstraint("id", name="pk_bridges"),
    sa.UniqueConstraint("name", name="uq_bridges_name"),
)

recordings = sa.Table(
    "recordings",
    metadata,
    sa.Column("id", sa.Integer, autoincrement=True, nullable=False),
    sa.Column("bridge_id", sa.Integer, nullable=False),
    sa.Column("sha256", sa.String(64), nullable=False),
    sa.Column("signal_sha256", sa.String(64), nullable=True),
    sa.Column("source_name", sa.String(SOURCE_NAME_MAX), nullable=True),
    sa.Column("format", sa.String(FORMAT_MAX), nullable=False),
    sa.Column("device", sa.String(DEVICE_MAX), nullable=True),
    sa.Column("start_time", UTCDateTime, nullable=False),
    sa.Column("duration_s", sa.Double, nullable=False),
    sa.Column("sample_rate_hz", sa.Double, nullable=False),
    sa.Column("activity", sa.String(ACTIVITY_MAX), nullable=False),
    sa.Column("pedestrian_mass_kg", sa.Double, nullable=True),
    sa.Column("ingested_at", UTCDateTime, nullable=False),
    sa.Column("raw_path", sa.String(200), nullable=False),
    sa.Column("size_bytes", sa.BigInteger, nullable=False),
    sa.Column("metadata", JSONType, nullable=False),
    sa.PrimaryKeyConstraint("id", name="pk_recordings"),
    sa.ForeignKeyConstraint(
        ["bridge_id"], ["bridges.id"], name="fk_recordings_bridge_id", ondelete="CASCADE"
    ),
    sa.UniqueConstraint("bridge_id", "sha256", name="uq_recordings_bridge_sha256"),
    sa.Index("ix_recordings_bridge_start", "bridge_id", "start_time"),
    sa.Index("ix_recordings_sha256", "sha256"),
    sa.Index("uq_recordings_bridge_signal", "bridge_id", "signal_sha256", unique=True),
)

peaks = sa.Table(
    "peaks",
    metadata,
    sa.Column("recording_id", sa.Integer, nullable=False),
    sa.Column("n_peaks", sa.Integer, nullable=False),
    sa.Column("frequency_hz", sa.LargeBinary, nullable=False),
    sa.Column("amplitude", sa.LargeBinary, nullable=False),
    sa.Column("snr", sa.LargeBinary, nullable=False),
    sa.Column("uncertainty_hz", sa.LargeBinary, nullable=False),
    sa.Column("labels", sa.Text, nullable=False),
    sa.PrimaryKeyConstraint("recording_id", name="pk_peaks"),
    sa.ForeignKeyConstraint(
        ["recording_id"], ["recordings.id"], name="fk_peaks_recording_id", ondelete="CASCADE"
    ),
)

consensus_windows = sa.Table(
    "consensus_windows",
    metadata,
    sa.Column("id", sa.Integer, autoincrement=True, nullable=False),
    sa.Column("bridge_id", sa.Integer, nullable=False),
    sa.Column("scheme", sa.String(40), nullable=False),
    sa.Column("window_start", UTCDateTime, nullable=False),
    sa.Column("window_end", UTCDateTime, nullable=False),
    sa.Column("computed_at", UTCDateTime, nullable=False),
    sa.Column("n_recordings", sa.Integer, nullable=False),
    sa.Column("params", JSONType, nullable=False),
    sa.PrimaryKeyConstraint("id", name="pk_consensus_windows"),
    sa.ForeignKeyConstraint(
        ["bridge_id"], ["bridges.id"], name="fk_consensus_windows_bridge_id", ondelete="CASCADE"
    ),
    sa.Index("ix_consensus_windows_bridge_start", "bridge_id", "window_start"),
)

consensus_modes = sa.Table(
    "consensus_modes",
    metadata,
    sa.Column("window_id", sa.Integer, nullable=False),
    sa.Column("rank", sa.Integer, nullable=False),
    sa.Column("frequency_hz", sa.Double, nullable=False),
    sa.Column("ci_low_hz", sa.Double, nullable=False),
    sa.Column("ci_high_hz", sa.Double, nullable=False),
    sa.Column("spread_hz", sa.Double, nullable=False),
    sa.Column("support", sa.Integer, nullable=False),
    sa.Column("recording_ids", JSONType, nullable=False),
    sa.PrimaryKeyConstraint("window_id", "rank", name="pk_consensus_modes"),
    sa.ForeignKeyConstraint(
        ["window_id"],
        ["consensus_windows.id"],
        name="fk_consensus_modes_window_id",
        ondelete="CASCADE",
    ),
)

#: The tables pedsense owns, in creation order.
TABLE_NAMES = tuple(metadata.tables)


def pack_peaks(rows: Sequence[PeakRow]) -> dict[str, Any]:
    """The ``peaks`` table values (without ``recording_id``) for one recording's peaks."""
    n = len(rows)
    nan = float("nan")
    f = np.array([p.frequency_hz for p in rows], PACKED_DTYPE)
    a = np.array([p.amplitude for p in rows], PACKED_DTYPE)
    s = np.array([nan if p.snr is None else p.snr for p in rows], PACKED_DTYPE)
    u = np.array(
        [nan if p.uncertainty_hz is None else p.uncertainty_hz for p in rows], PACKED_DTYPE
    )
    return {
        "n_peaks": n,
        "frequency_hz": f.tobytes(),
        "amplitude": a.tobytes(),
        "snr": s.tobytes(),
        "uncertainty_hz": u.tobytes(),
        "labels": json.dumps([p.label for p in rows], ensure_ascii=False),
    }


def unpack_peaks(row: Any) -> list[PeakRow]:
    """One ``peaks`` row (mapping or Row with the table's columns) back to PeakRows."""
    m = row._mapping if hasattr(row, "_mapping") else row
    n = int(m["n_peaks"])
    cols = {
        k: np.frombuffer(bytes(m[k]), dtype=PACKED_DTYPE, count=n)
        for k in ("frequency_hz", "amplitude", "snr", "uncertainty_hz")
    }
    labels = json.loads(m["labels"])
    out = []
    for i in range(n):
        snr = float(cols["snr"][i])
        unc = float(cols["uncertainty_hz"][i])
        out.append(
            PeakRow(
                frequency_hz=float(cols["frequency_hz"][i]),
                amplitude=float(cols["amplitude"][i]),
                snr=None if np.isnan(snr) else snr,
                label=labels[i],
                uncertainty_hz=None if np.isnan(unc) else unc,
            )
        )
    return out
