"""Archived studies: ``studies.archived_at`` (null: not archived).

Study names are unique from now on, but the service checks it (under a lock), not the
database: a database made earlier may hold two studies of one name (two studies made from the
preset were both called after it), and they are left as they are rather than renamed behind
the experimenter's back, since a report or a script may cite them. The price: no unique index
guards the names, so every writer of a name goes through ``demoshape.services.studies``; the
command line tells such duplicates apart by id and names both ids when a name is ambiguous.

Revision ID: 0006
Revises: 0005
"""

from __future__ import annotations

import sqlalchemy as sa
from alembic import op

from demoshape.store.types import UTCDateTime

revision = "0006"
down_revision = "0005"
branch_labels = None
depends_on = None


def upgrade() -> None:
    with op.batch_alter_table("studies") as batch:
        batch.add_column(sa.Column("archived_at", UTCDateTime(), nullable=True))


def downgrade() -> None:
    with op.batch_alter_table("studies") as batch:
        batch.drop_column("archived_at")
