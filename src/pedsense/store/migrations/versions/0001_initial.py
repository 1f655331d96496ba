"""Initial schema: bridges, recordings, peaks, consensus windows and modes.

Revision ID: 0001
Revises:
Create Date: 2026-12-13
"""

from __future__ import annotations

from collections.abc import Sequence

import sqlalchemy as sa
from alembic import op
from sqlalchemy.dialects import postgresql

revision: str = "0001"
down_revision: str | None = None
branch_labels: str | Sequence[str] | None = None
depends_on: str | Sequence[str] | None = None

# Frozen copies of the column types as they were at this revision (a migration
# must not change when the models change later).
TS = sa.DateTime(timezone=True)
JSON = sa.JSON().with_variant(postgresql.JSONB(), "postgresql")


def upgrade() -> None:
    op.create_table(
        "bridges",
        sa.Column("id", sa.Integer, autoincrement=True, nullable=False),
        sa.Column("name", sa.String(200), nullable=False),
        sa.Column("span_m", sa.Double, nullable=False),
        sa.Column("notes", sa.Text, nullable=False),
        sa.Column("created_at", TS, nullable=False),
        sa.PrimaryKeyConstraint("id", name="pk_bridges"),
        sa.UniqueConstraint("name", name="uq_bridges_name"),
    )
    op.create_table(
        "recordings",
        sa.Column("id", sa.Integer, autoincrement=True, nullable=False),
        sa.Column("bridge_id", sa.Integer, nullable=False),
        sa.Column("sha256", sa.String(64), nullable=False),
        sa.Column("source_name", sa.String(500), nullable=True),
        sa.Column("format", sa.String(40), nullable=False),
        sa.Column("device", sa.String(200), nullable=True),
        sa.Column("start_time", TS, nullable=False),
        sa.Column("duration_s", sa.Double, nullable=False),
        sa.Column("sample_rate_hz", sa.Double, nullable=False),
        sa.Column("activity", sa.String(40), nullable=False),
        sa.Column("pedestrian_mass_kg", sa.Double, nullable=True),
        sa.Column("ingested_at", TS, nullable=False),
        sa.Column("raw_path", sa.String(200), nullable=False),
        sa.Column("size_bytes", sa.BigInteger, nullable=False),
        sa.Column("metadata", JSON, nullable=False),
        sa.PrimaryKeyConstraint("id", name="pk_recordings"),
        sa.ForeignKeyConstraint(
            ["bridge_id"], ["bridges.id"], name="fk_recordings_bridge_id", ondelete="CASCADE"
        ),
        sa.UniqueConstraint("bridge_id", "sha256", name="uq_recordings_bridge_sha256"),
    )
    op.create_index("ix_recordings_bridge_start", "recordings", ["bridge_id", "start_time"])
    op.create_index("ix_recordings_sha256", "recordings", ["sha256"])
    op.create_table(
        "peaks",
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
    op.create_table(
        "consensus_windows",
        sa.Column("id", sa.Integer, autoincrement=True, nullable=False),
        sa.Column("bridge_id", sa.Integer, nullable=False),
        sa.Column("scheme", sa.String(40), nullable=False),
        sa.Column("window_start", TS, nullable=False),
        sa.Column("window_end", TS, nullable=False),
        sa.Column("computed_at", TS, nullable=False),
        sa.Column("n_recordings", sa.Integer, nullable=False),
        sa.Column("params", JSON, nullable=False),
        sa.PrimaryKeyConstraint("id", name="pk_consensus_windows"),
        sa.ForeignKeyConstraint(
            ["bridge_id"],
            ["bridges.id"],
            name="fk_consensus_windows_bridge_id",
            ondelete="CASCADE",
        ),
    )
    op.create_index(
        "ix_consensus_windows_bridge_start", "consensus_windows", ["bridge_id", "window_start"]
    )
    op.create_table(
        "consensus_modes",
        sa.Column("window_id", sa.Integer, nullable=False),
        sa.Column("rank", sa.Integer, nullable=False),
        sa.Column("frequency_hz", sa.Double, nullable=False),
        sa.Column("ci_low_hz", sa.Double, nullable=False),
        sa.Column("ci_high_hz", sa.Double, nullable=False),
        sa.Column("spread_hz", sa.Double, nullable=False),
        sa.Column("support", sa.Integer, nullable=False),
        sa.Column("recording_ids", JSON, nullable=False),
        sa.PrimaryKeyConstraint("window_id", "rank", name="pk_consensus_modes"),
        sa.ForeignKeyConstraint(
            ["window_id"],
            ["consensus_windows.id"],
            name="fk_consensus_modes_window_id",
            ondelete="CASCADE",
        ),
    )


def downgrade() -> None:
    op.drop_table("consensus_modes")
    op.drop_index("ix_consensus_windows_bridge_start", table_name="consensus_windows")
    op.drop_table("consensus_windows")
    op.drop_table("peaks")
    op.drop_index("ix_recordings_sha256", table_name="recordings")
    op.drop_index("ix_recordings_bridge_start", table_name="recordings")
    op.drop_table("recordings")
    op.drop_table("bridges")
