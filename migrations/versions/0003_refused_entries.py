"""Refused entries: throws a station typed that the server refused, kept until dealt with.

Revision ID: 0003
Revises: 0002
"""

from __future__ import annotations

import sqlalchemy as sa
from alembic import op

from demoshape.store.types import UTCDateTime

revision = "0003"
down_revision = "0002"
branch_labels = None
depends_on = None


def upgrade() -> None:
    op.create_table(
        "refused_entries",
        sa.Column("id", sa.Integer(), nullable=False),
        sa.Column("participant_id", sa.Integer(), nullable=False),
        sa.Column("idempotency_key", sa.String(length=200), nullable=False),
        sa.Column("landing_distance_m", sa.Float(), nullable=True),
        sa.Column("robot_base_position_m", sa.Float(), nullable=True),
        sa.Column("instruction", sa.JSON(), nullable=False),
        sa.Column("station", sa.String(length=120), nullable=False),
        sa.Column("status", sa.Integer(), nullable=False),
        sa.Column("reason", sa.Text(), nullable=False),
        sa.Column("typed_at", UTCDateTime(), nullable=False),
        sa.Column("created_at", UTCDateTime(), nullable=False),
        sa.Column("closed_at", UTCDateTime(), nullable=True),
        sa.Column("resolution", sa.String(length=20), nullable=True),
        sa.Column("dismiss_reason", sa.Text(), nullable=True),
        sa.Column("demonstration_id", sa.Integer(), nullable=True),
        sa.ForeignKeyConstraint(["participant_id"], ["participants.id"]),
        sa.ForeignKeyConstraint(["demonstration_id"], ["demonstrations.id"]),
        sa.PrimaryKeyConstraint("id"),
        sa.UniqueConstraint("participant_id", "idempotency_key"),
    )
    with op.batch_alter_table("refused_entries") as batch:
        batch.create_index(
            batch.f("ix_refused_entries_participant_id"), ["participant_id"], unique=False
        )


def downgrade() -> None:
    with op.batch_alter_table("refused_entries") as batch:
        batch.drop_index(batch.f("ix_refused_entries_participant_id"))
    op.drop_table("refused_entries")
