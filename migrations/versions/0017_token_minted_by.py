"""Which token minted a token: ``api_tokens.minted_by``.

A token minted through the API that expires no later than the token it was minted with is
revoked with it (a sign-out ends what the sign-in minted); this column names that token.
Nullable and without a foreign key: null for a sign-in's token, one made on the command line,
an admin's that outlives its minting token and every token stored before, which all stay as
they were; the store deletes a token's minted ones whenever it deletes the token, so no id
it holds outlives its row.

Revision ID: 0017
Revises: 0016
"""

from __future__ import annotations

import sqlalchemy as sa
from alembic import op

revision = "0017"
down_revision = "0016"
branch_labels = None
depends_on = None


def upgrade() -> None:
    with op.batch_alter_table("api_tokens") as batch:
        batch.add_column(sa.Column("minted_by", sa.Integer(), nullable=True))
        batch.create_index("ix_api_tokens_minted_by", ["minted_by"])


def downgrade() -> None:
    with op.batch_alter_table("api_tokens") as batch:
        batch.drop_index("ix_api_tokens_minted_by")
        batch.drop_column("minted_by")
