"""Events remember the input they were derived from (cause_seq), so a restart records what a crash left undone.

Revision ID: 0002
Revises: 0001
Create Date: 2026-12-24
"""

from __future__ import annotations

import sqlalchemy as sa
from alembic import op

revision = "0002"
down_revision = "0001"
branch_labels = None
depends_on = None


def upgrade() -> None:
    # NULL for inputs and for derived events logged before this revision
    op.add_column("events", sa.Column("cause_seq", sa.Integer, nullable=True))


def downgrade() -> None:
    with op.batch_alter_table("events") as batch:
        batch.drop_column("cause_seq")
