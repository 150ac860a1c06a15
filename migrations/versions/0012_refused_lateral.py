"""Refused entries over two features: ``refused_entries.lateral_offset_m`` (the second
measurement as typed) and ``robot_base_position_y_m`` (where the robot stood sideways).

Both are nullable and stay null for the refusals of a protocol over one feature and for every
refusal recorded before: nothing about an existing refusal changes.

Revision ID: 0012
Revises: 0011
"""

from __future__ import annotations

import sqlalchemy as sa
from alembic import op

revision = "0012"
down_revision = "0011"
branch_labels = None
depends_on = None


def upgrade() -> None:
    with op.batch_alter_table("refused_entries") as batch:
        batch.add_column(sa.Column("lateral_offset_m", sa.Float(), nullable=True))
        batch.add_column(sa.Column("robot_base_position_y_m", sa.Float(), nullable=True))


def downgrade() -> None:
    with op.batch_alter_table("refused_entries") as batch:
        batch.drop_column("robot_base_position_y_m")
        batch.drop_column("lateral_offset_m")
