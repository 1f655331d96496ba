"""Bridges get an optional mass per length (kg/m), for the known-modal-mass consensus.

Revision ID: 0002
Revises: 0001
Create Date: 2026-12-15
"""

from __future__ import annotations

from collections.abc import Sequence

import sqlalchemy as sa
from alembic import op

revision: str = "0002"
down_revision: str | None = "0001"
branch_labels: str | Sequence[str] | None = None
depends_on: str | Sequence[str] | None = None


def upgrade() -> None:
    with op.batch_alter_table("bridges") as batch:
        batch.add_column(sa.Column("mass_per_length_kgm", sa.Double, nullable=True))


def downgrade() -> None:
    with op.batch_alter_table("bridges") as batch:
        batch.drop_column("mass_per_length_kgm")
