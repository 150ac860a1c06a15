"""Roles and expiring tokens: ``users.role``, ``api_tokens.expires_at``.

The first account (the admin that start-up created) becomes ``admin``, any other
``experimenter``; tokens issued without a user (``demoshape token create``) become the admin's.

Revision ID: 0005
Revises: 0004
"""

from __future__ import annotations

import sqlalchemy as sa
from alembic import op

from demoshape.store.types import UTCDateTime

revision = "0005"
down_revision = "0004"
branch_labels = None
depends_on = None


def upgrade() -> None:
    with op.batch_alter_table("users") as batch:
        batch.add_column(
            sa.Column(
                "role", sa.String(length=20), nullable=False, server_default="experimenter"
            )
        )
    with op.batch_alter_table("api_tokens") as batch:
        batch.add_column(sa.Column("expires_at", UTCDateTime(), nullable=True))
    op.execute("UPDATE users SET role = 'admin' WHERE id = (SELECT MIN(id) FROM users)")
    op.execute(
        "UPDATE api_tokens SET user_id = (SELECT MIN(id) FROM users) WHERE user_id IS NULL"
    )


def downgrade() -> None:
    with op.batch_alter_table("api_tokens") as batch:
        batch.drop_column("expires_at")
    with op.batch_alter_table("users") as batch:
        batch.drop_column("role")
