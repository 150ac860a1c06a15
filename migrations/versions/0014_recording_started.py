"""The kinesthetic recording last started for a session: ``participants.recording_version``
and ``participants.recording_run``.

The session's version the recording belongs to and the name of the server run that started
it, so that a throw at that version stored by a later run (the server restarted, and with it
the memory that held the recording) says its recording was lost (``restarted``) instead of
nothing. Nullable: null means no recording was started since this column existed, which is
what every session before says; nothing stored before changes.

Revision ID: 0014
Revises: 0013
"""

from __future__ import annotations

import sqlalchemy as sa
from alembic import op

revision = "0014"
down_revision = "0013"
branch_labels = None
depends_on = None


def upgrade() -> None:
    with op.batch_alter_table("participants") as batch:
        batch.add_column(sa.Column("recording_version", sa.Integer(), nullable=True))
        batch.add_column(sa.Column("recording_run", sa.String(length=32), nullable=True))


def downgrade() -> None:
    with op.batch_alter_table("participants") as batch:
        batch.drop_column("recording_run")
        batch.drop_column("recording_version")
