"""How the robot got to each throw's position: ``demonstrations.robot_moved_by``.

``robot`` (it reported arriving there), ``manual`` (moved by hand, confirmed with the throw)
or ``unconfirmed``. The throws stored before a robot could be attached take ``unconfirmed``:
nothing recorded how their robot was moved.

Revision ID: 0008
Revises: 0007
"""

from __future__ import annotations

import sqlalchemy as sa
from alembic import op

revision = "0008"
down_revision = "0007"
branch_labels = None
depends_on = None


def upgrade() -> None:
    with op.batch_alter_table("demonstrations") as batch:
        batch.add_column(
            sa.Column(
                "robot_moved_by",
                sa.String(length=20),
                server_default="unconfirmed",
                nullable=False,
            )
        )


def downgrade() -> None:
    with op.batch_alter_table("demonstrations") as batch:
        batch.drop_column("robot_moved_by")
