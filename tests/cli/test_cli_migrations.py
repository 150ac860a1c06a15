"""Migrations only after a backup, a newer release's schema refused without writing, and a
malformed database replaced by ``restore --force`` (kept aside, not deleted)."""

from __future__ import annotations

import os
import sqlite3
from contextlib import closing
from datetime import UTC, datetime
from pathlib import Path

import pytest
from alembic import command
from typer.testing import CliRunner

from demoshape.cli import app
from demoshape.services import backups
from demoshape.services.context import context_for
from demoshape.services.startup import prepare
from demoshape.settings import Settings
from demoshape.store.backup_files import backup_folder, listed
from demoshape.store.database import Database
from demoshape.store.migrate import alembic_config, head_revisions, upgrade
from demoshape.store.models import Study
from demoshape.web.app import announce
from support.api import settings_for
from support.databases import fresh_database

runner = CliRunner()
OLDER = "0013"


def _cli(settings: Settings, *args: str) -> tuple[int, str, str]:
    env = {"DATABASE_URL": settings.database_url, "DEMOSHAPE_DATA_DIR": str(settings.data_dir)}
    result = runner.invoke(app, list(args), env=env)
    return result.exit_code, result.stdout, result.stderr


def _database_at(settings: Settings, revision: str, studies: int = 2) -> None:
    """The settings' database with ``studies`` studies, migrated to ``revision`` only."""
    upgrade(settings.database_url)
    database = Database(settings.database_url)
    with database.writing() as session:
        for k in range(studies):
            session.add(Study(name=f"kept {k}", created_at=datetime.now(UTC)))
    database.dispose()
    command.downgrade(alembic_config(settings.database_url), revision)


def test_start_up_backs_the_database_up_before_migrating_it(
    tmp_path: Path,
    database_url: str,
    database_backend: str,
    request: pytest.FixtureRequest,
    capsys: pytest.CaptureFixture[str],
) -> None:
    settings = settings_for(tmp_path, database_url)
    _database_at(settings, OLDER)
    context = context_for(settings)
    try:
        report = prepare(settings, context)
    finally:
        context.dispose()
    migration = report.migration
    assert migration.before == {OLDER} and migration.after == head_revisions()
    assert migration.backup is not None and migration.no_backup_reason is None
    saved = migration.backup
    assert saved.kind == "before-migration" and saved.before_revision == max(head_revisions())
    assert listed(backup_folder(settings.data_dir)) == [saved]
    announce(report)
    assert f"demoshape restore --force {saved.path}" in capsys.readouterr().out

    # The backup is the database as it was: at the older migration, with its studies.
    (tmp_path / "restored").mkdir()
    with fresh_database(database_backend, tmp_path / "restored", request) as url:
        restored = settings_for(tmp_path / "restored", url)
        code, _out, err = _cli(restored, "restore", str(saved.path))
        assert code == 0, err
        assert _studies(restored) == ["kept 0", "kept 1"]


def _studies(settings: Settings) -> list[str]:
    database = Database(settings.database_url)
    try:
        with database.reading() as session:
            return sorted(study.name for study in session.query(Study))
    finally:
        database.dispose()


def test_a_new_database_and_one_at_head_take_no_backup(tmp_path: Path) -> None:
    settings = settings_for(tmp_path)
    assert backups.migrate(settings).backup is None  # new: nothing to go back to
    assert backups.migrate(settings).migrated is False
    assert listed(backup_folder(settings.data_dir)) == []


def test_postgresql_without_pg_dump_migrates_and_says_there_is_no_backup(
    tmp_path: Path, database_url: str, database_backend: str, monkeypatch: pytest.MonkeyPatch
) -> None:
    settings = settings_for(tmp_path, database_url)
    _database_at(settings, OLDER)
    if database_backend == "postgresql":
        monkeypatch.setenv("PATH", str(tmp_path / "no-tools"))
    report = backups.migrate(settings)
    assert report.after == head_revisions()
    if database_backend == "postgresql":
        assert report.backup is None
        assert report.no_backup_reason == "pg_dump is not on PATH (PostgreSQL's client tools)"
    else:
        assert report.backup is not None


def test_a_database_a_newer_release_migrated_is_refused_without_a_write(tmp_path: Path) -> None:
    settings = settings_for(tmp_path)
    upgrade(settings.database_url)
    database = Path(settings.database_url.removeprefix("sqlite:///"))
    with closing(sqlite3.connect(database)) as connection, connection:
        connection.execute("UPDATE alembic_version SET version_num = '0099'")
    before = database.read_bytes()
    for command_line in (["serve", "--port", "8999"], ["token", "list"], ["user", "list"]):
        code, out, err = _cli(settings, *command_line)
        assert code == 2, (command_line, out, err)
        lines = err.strip().splitlines()
        assert len(lines) == 1 and "migration 0099" in lines[0] and "newer release" in lines[0]
        assert "Traceback" not in out + err
    assert database.read_bytes() == before
    assert not backup_folder(settings.data_dir).exists()


def test_restore_force_replaces_a_malformed_database_and_keeps_it_aside(tmp_path: Path) -> None:
    source = settings_for(tmp_path / "source")
    _database_at(source, max(head_revisions()), studies=1)
    good = tmp_path / "good.db"
    code, _, err = _cli(source, "backup", "--to", str(good))
    assert code == 0, err
    damaged = settings_for(tmp_path / "damaged")
    database = Path(damaged.database_url.removeprefix("sqlite:///"))
    database.parent.mkdir()
    database.write_bytes(b"SQLite format 3\x00" + os.urandom(8192))

    code, _, err = _cli(damaged, "restore", str(good))
    assert code == 2 and "--force" in err
    code, out, err = _cli(damaged, "restore", "--force", str(good))
    assert code == 0, err
    assert "the unreadable database is kept at" in out
    assert _studies(damaged) == ["kept 0"]
    assert len(list(database.parent.glob("demoshape.db.damaged-*"))) == 1
