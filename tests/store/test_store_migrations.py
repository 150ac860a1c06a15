"""The real migrations match the models on SQLite and PostgreSQL; SQLite's pragmas hold."""

from __future__ import annotations

from datetime import UTC, datetime, timedelta, timezone
from pathlib import Path

from alembic.autogenerate import compare_metadata
from alembic.runtime.migration import MigrationContext
from sqlalchemy import text

from demoshape.store.checkpoint import WalCheckpointer, checkpoint_once
from demoshape.store.database import Database, sqlite_file
from demoshape.store.migrate import is_at_head, upgrade
from demoshape.store.models import Base, Study


def _url(tmp_path: Path) -> str:
    return f"sqlite:///{tmp_path / 'nested' / 'demoshape.db'}"


def test_migrations_create_exactly_the_models(empty_database_url: str) -> None:
    url = empty_database_url
    assert not is_at_head(url)
    upgrade(url)
    assert is_at_head(url)
    upgrade(url)  # applying again is a no-op
    database = Database(url)
    with database.read_engine.connect() as connection:
        differences = compare_metadata(MigrationContext.configure(connection), Base.metadata)
    database.dispose()
    assert differences == []


def test_sqlite_runs_in_wal_with_foreign_keys_and_a_busy_timeout(tmp_path: Path) -> None:
    url = _url(tmp_path)
    upgrade(url)
    database = Database(url)
    with database.reading() as session:
        assert session.execute(text("PRAGMA journal_mode")).scalar() == "wal"
        assert session.execute(text("PRAGMA foreign_keys")).scalar() == 1
        assert int(session.execute(text("PRAGMA busy_timeout")).scalar() or 0) >= 1000
        assert session.execute(text("PRAGMA wal_autocheckpoint")).scalar() == 0
    database.dispose()
    assert sqlite_file(url) == tmp_path / "nested" / "demoshape.db"
    assert sqlite_file("postgresql+psycopg://db/demoshape") is None


def test_timestamps_come_back_as_the_same_utc_instant(database_url: str) -> None:
    database = Database(database_url)
    local = datetime(2026, 3, 1, 12, 30, tzinfo=timezone(timedelta(hours=2)))
    with database.writing() as session:
        session.add(Study(name="s", created_at=local))
    with database.reading() as session:
        stored = session.get(Study, 1)
        assert stored is not None
        assert stored.created_at == local
        assert stored.created_at.tzinfo == UTC
    database.dispose()


def test_a_failed_write_transaction_leaves_nothing(database_url: str) -> None:
    database = Database(database_url)
    try:
        with database.writing() as session:
            session.add(Study(name="half", created_at=datetime.now(UTC)))
            session.flush()
            raise RuntimeError("boom")
    except RuntimeError:
        pass
    with database.reading() as session:
        assert session.execute(text("SELECT count(*) FROM studies")).scalar() == 0
    database.dispose()


def test_the_background_checkpointer_folds_the_wal_into_the_database(tmp_path: Path) -> None:
    url = _url(tmp_path)
    upgrade(url)
    database = Database(url)
    with database.writing() as session:
        for k in range(50):
            session.add(Study(name=f"s{k}", created_at=datetime.now(UTC)))
    checkpointer = WalCheckpointer(tmp_path / "nested" / "demoshape.db", interval_s=0.05)
    checkpointer.start()
    checkpointer.stop()
    busy, frames, done = checkpoint_once(tmp_path / "nested" / "demoshape.db")
    assert busy == 0 and frames == done
    database.dispose()
