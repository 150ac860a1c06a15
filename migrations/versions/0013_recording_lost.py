"""A kinesthetic recording broken before its throw: ``demonstrations.recording_lost``.

Why a throw stored without a trajectory has none although a recording for it was under way:
``connection`` (the robot's connection was lost), ``detached`` (the experimenter detached or
replaced the robot) or ``taken_over`` (another session took the robot over). Nullable: null
means nothing was lost, which is what every throw stored before says; nothing about an
existing throw changes.

Revision ID: 0013
Revises: 0012
"""

from __future__ import annotations

import sqlalchemy as sa
from alembic import op

revision = "0013"
down_revision = "0012"
branch_labels = None
depends_on = None


def upgrade() -> None:
    with op.batch_alter_table("demonstrations") as batch:
        batch.add_column(sa.Column("recording_lost", sa.String(length=20), nullable=True))


def downgrade() -> None:
    with op.batch_alter_table("demonstrations") as batch:
        batch.drop_column("recording_lost")
