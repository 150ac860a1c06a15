"""The login rate limit's counted attempts: ``login_attempts``, shared by every server process.

Revision ID: 0009
Revises: 0008
"""

from __future__ import annotations

import sqlalchemy as sa
from alembic import op

from demoshape.store.types import UTCDateTime

revision = "0009"
down_revision = "0008"
branch_labels = None
depends_on = None


def upgrade() -> None:
    op.create_table(
        "login_attempts",
        sa.Column("id", sa.Integer(), primary_key=True),
        sa.Column("address", sa.String(length=100), nullable=False),
        sa.Column("username", sa.String(length=80), nullable=False),
        sa.Column("started_at", UTCDateTime(), nullable=False),
    )
    op.create_index("ix_login_attempts_address", "login_attempts", ["address"])
    op.create_index("ix_login_attempts_started_at", "login_attempts", ["started_at"])


def downgrade() -> None:
    op.drop_index("ix_login_attempts_started_at", "login_attempts")
    op.drop_index("ix_login_attempts_address", "login_attempts")
    op.drop_table("login_attempts")
