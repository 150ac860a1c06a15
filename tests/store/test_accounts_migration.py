"""Migration 0005 on SQLite and PostgreSQL: the existing admin becomes ``admin``, the other
accounts ``experimenter``, and the tokens issued without a user become the admin's."""

from __future__ import annotations

from alembic import command
from sqlalchemy import text

from demoshape.store.database import Database
from demoshape.store.migrate import alembic_config, upgrade


def test_existing_accounts_and_script_tokens_after_0005(empty_database_url: str) -> None:
    command.upgrade(alembic_config(empty_database_url), "0004")
    database = Database(empty_database_url)
    with database.writing() as session:
        for name in ("admin", "later"):
            session.execute(
                text(
                    "INSERT INTO users (username, password_hash, created_at) "
                    "VALUES (:name, 'scrypt$00$00', CURRENT_TIMESTAMP)"
                ),
                {"name": name},
            )
        session.execute(
            text(
                "INSERT INTO api_tokens (token_sha256, name, user_id, created_at) "
                "VALUES ('ab', 'old script', NULL, CURRENT_TIMESTAMP)"
            )
        )
    database.dispose()
    upgrade(empty_database_url)
    database = Database(empty_database_url)
    with database.reading() as session:
        roles = session.execute(text("SELECT username, role FROM users ORDER BY id")).all()
        token = session.execute(text("SELECT user_id, expires_at FROM api_tokens")).one()
        admin_id = session.execute(text("SELECT id FROM users WHERE username = 'admin'")).scalar()
    database.dispose()
    assert [tuple(row) for row in roles] == [("admin", "admin"), ("later", "experimenter")]
    assert tuple(token) == (admin_id, None)
