"""A protocol over two features: ``demonstrations.lateral_offset_m``, ``robot_base_position_y_m``
and ``target_cell`` (the cell asked for, as its two intervals).

All three are nullable and stay null for the throws of a protocol over one feature, whatever
was stored before: nothing about an existing throw changes.

Revision ID: 0011
Revises: 0010
"""

from __future__ import annotations

import sqlalchemy as sa
from alembic import op

revision = "0011"
down_revision = "0010"
branch_labels = None
depends_on = None


def upgrade() -> None:
    with op.batch_alter_table("demonstrations") as batch:
        batch.add_column(sa.Column("lateral_offset_m", sa.Float(), nullable=True))
        batch.add_column(sa.Column("robot_base_position_y_m", sa.Float(), nullable=True))
        batch.add_column(sa.Column("target_cell", sa.JSON(), nullable=True))


def downgrade() -> None:
    with op.batch_alter_table("demonstrations") as batch:
        batch.drop_column("target_cell")
        batch.drop_column("robot_base_position_y_m")
        batch.drop_column("lateral_offset_m")
