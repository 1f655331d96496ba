"""Recordings get an optional hash of their samples, so one recording stored from two
different files (a CSV, and the same CSV zipped) is stored once.

Revision ID: 0003
Revises: 0002
Create Date: 2026-12-22
"""

from __future__ import annotations

from collections.abc import Sequence

import sqlalchemy as sa
from alembic import op

revision: str = "0003"
down_revision: str | None = "0002"
branch_labels: str | Sequence[str] | None = None
depends_on: str | Sequence[str] | None = None


def upgrade() -> None:
    with op.batch_alter_table("recordings") as batch:
        batch.add_column(sa.Column("signal_sha256", sa.String(64), nullable=True))
    # NULLs are distinct in a unique index (SQLite and PostgreSQL): rows stored before
    # 0003, or by callers that give no hash, never collide.
    op.create_index("uq_recordings_bridge_signal", "recordings", ["bridge_id", "signal_sha256"],
                    unique=True)


def downgrade() -> None:
    op.drop_index("uq_recordings_bridge_signal", table_name="recordings")
    with op.batch_alter_table("recordings") as batch:
        batch.drop_column("signal_sha256")
