"""Exact policies solved off the request path: ``planner_solves``, one row per policy file.

A study whose exact policy is too large to solve in a request is stored at once; this row
says, to every server process, whether its policy is being solved (and by which process),
ready (with its checksum) or failed (with the reason). Nothing stored before changes: a study
made before this table existed has its policy on disk already.

Revision ID: 0016
Revises: 0015
"""

from __future__ import annotations

import sqlalchemy as sa
from alembic import op

from demoshape.store.types import UTCDateTime

revision = "0016"
down_revision = "0015"
branch_labels = None
depends_on = None


def upgrade() -> None:
    op.create_table(
        "planner_solves",
        sa.Column("policy", sa.String(length=200), primary_key=True),
        sa.Column("state", sa.String(length=16), nullable=False),
        sa.Column("detail", sa.Text(), nullable=True),
        sa.Column("checksum", sa.String(length=64), nullable=True),
        sa.Column("problem", sa.JSON(), nullable=False),
        sa.Column("objective", sa.String(length=16), nullable=False),
        sa.Column("solver", sa.String(length=100), nullable=True),
        sa.Column("requested_at", UTCDateTime(), nullable=False),
        sa.Column("finished_at", UTCDateTime(), nullable=True),
    )


def downgrade() -> None:
    op.drop_table("planner_solves")
