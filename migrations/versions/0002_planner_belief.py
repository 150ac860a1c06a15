"""Demonstrations record what an adaptive planner believed about the teacher.

Revision ID: 0002
Revises: 0001
"""

from __future__ import annotations

import sqlalchemy as sa
from alembic import op

revision = "0002"
down_revision = "0001"
branch_labels = None
depends_on = None


def upgrade() -> None:
    with op.batch_alter_table("demonstrations") as batch:
        batch.add_column(sa.Column("planner_belief", sa.JSON(), nullable=True))


def downgrade() -> None:
    with op.batch_alter_table("demonstrations") as batch:
        batch.drop_column("planner_belief")
