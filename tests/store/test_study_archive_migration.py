"""Migration 0006 on SQLite and PostgreSQL: studies that share a name (made before names were
unique) are kept as they are, none archived."""

from __future__ import annotations

from alembic import command
from sqlalchemy import text

from demoshape.store.database import Database
from demoshape.store.migrate import alembic_config, upgrade


def test_duplicate_names_survive_0006_unchanged(empty_database_url: str) -> None:
    command.upgrade(alembic_config(empty_database_url), "0005")
    database = Database(empty_database_url)
    with database.writing() as session:
        for name in ("paper-ballthrow", "paper-ballthrow", "other"):
            session.execute(
                text("INSERT INTO studies (name, created_at) VALUES (:name, CURRENT_TIMESTAMP)"),
                {"name": name},
            )
    database.dispose()
    upgrade(empty_database_url)
    database = Database(empty_database_url)
    with database.reading() as session:
        rows = session.execute(text("SELECT name, archived_at FROM studies ORDER BY id")).all()
    database.dispose()
    assert [tuple(row) for row in rows] == [
        ("paper-ballthrow", None),
        ("paper-ballthrow", None),
        ("other", None),
    ]
