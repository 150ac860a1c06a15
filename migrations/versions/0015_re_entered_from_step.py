"""A refused entry re-entered in another step: ``demonstrations.re_entered_from_step_index``.

The index of the step a refused entry was typed under, kept with the throw that re-entered it
when that throw was stored in another step (the experimenter confirmed it), so that the data
say which throws were not stored where they were typed. Nullable: null means the throw was
not re-entered from another step, which is what every throw stored before says; nothing about
an existing throw changes.

Revision ID: 0015
Revises: 0014
"""

from __future__ import annotations

import sqlalchemy as sa
from alembic import op

revision = "0015"
down_revision = "0014"
branch_labels = None
depends_on = None


def upgrade() -> None:
    with op.batch_alter_table("demonstrations") as batch:
        batch.add_column(sa.Column("re_entered_from_step_index", sa.Integer(), nullable=True))


def downgrade() -> None:
    with op.batch_alter_table("demonstrations") as batch:
        batch.drop_column("re_entered_from_step_index")
