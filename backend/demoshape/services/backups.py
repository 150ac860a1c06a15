"""Back up the configured database, restore it, and migrate it only after a backup.

A backup is safe while the server runs; a restore checks the file first and migrates the
result to head (see :mod:`demoshape.store.backup`). Migrations change a database in place and
cannot be undone, so :func:`migrate` first copies a database that holds data into
``DATA_DIR/backups`` (``...-before-<revision>``), the way back to the release before. On
PostgreSQL that needs ``pg_dump``; without it the migration goes ahead and the report says
there is no backup (the price of not refusing to start over a missing client tool).
"""

from __future__ import annotations

import shutil
from collections.abc import Callable
from dataclasses import dataclass
from datetime import datetime
from pathlib import Path

from demoshape.settings import Settings
from demoshape.store import backup as store_backup
from demoshape.store.backup_files import BackupFile, backup_folder, take
from demoshape.store.backup_schedule import BackupScheduler
from demoshape.store.database import is_sqlite
from demoshape.store.migrate import current_revisions, head_revisions, refuse_newer, upgrade
from demoshape.store.types import utc_now

BackupError = store_backup.BackupError
"""A backup or restore that cannot go ahead: a bad file, a busy or non-empty database."""


@dataclass(frozen=True)
class MigrationReport:
    """What :func:`migrate` did: the revisions before and after, the backup taken first, or
    why none was (``None`` for both when nothing needed migrating or saving)."""

    before: frozenset[str]
    after: frozenset[str]
    backup: BackupFile | None = None
    no_backup_reason: str | None = None

    @property
    def migrated(self) -> bool:
        """Whether migrations were applied."""
        return self.before != self.after


def back_up(settings: Settings, target: Path) -> store_backup.BackupResult:
    """Back up ``settings``' database to ``target`` (replaced atomically)."""
    return store_backup.backup(settings.database_url, target)


def restore(settings: Settings, source: Path, *, force: bool) -> store_backup.BackupResult:
    """Replace ``settings``' database with the backup ``source``, then migrate it to head."""
    return store_backup.restore(settings.database_url, source, force=force)


def migrate(settings: Settings, clock: Callable[[], datetime] = utc_now) -> MigrationReport:
    """Bring ``settings``' database to the newest migration, backing it up first.

    Raises :class:`demoshape.store.migrate.SchemaTooNewError`, writing nothing, when a newer
    release migrated it. A database with no migration yet (a new one) is not backed up.
    """
    url = settings.database_url
    before = current_revisions(url)
    refuse_newer(before)
    heads = head_revisions()
    if before == heads:
        return MigrationReport(before, before)
    saved, reason = None, None
    if before:
        saved, reason = _backup_before(url, settings.data_dir, clock(), max(heads))
    upgrade(url)
    return MigrationReport(before, heads, saved, reason)


def _backup_before(
    url: str, data_dir: Path, now: datetime, revision: str
) -> tuple[BackupFile | None, str | None]:
    if not is_sqlite(url) and shutil.which("pg_dump") is None:
        return None, "pg_dump is not on PATH (PostgreSQL's client tools)"
    taken, _result = take(url, backup_folder(data_dir), now, before_revision=revision)
    return taken, None


def refuse_newer_schema(settings: Settings) -> None:
    """Raise :class:`demoshape.store.migrate.SchemaTooNewError` when a newer release migrated
    ``settings``' database (checked before the server starts anything)."""
    refuse_newer(current_revisions(settings.database_url))


def scheduler(settings: Settings) -> BackupScheduler | None:
    """The server's backup schedule on ``settings`` (``None`` when it is off), not started."""
    interval = settings.backup_every_s
    if interval == 0:
        return None
    folder = backup_folder(settings.data_dir)
    return BackupScheduler(settings.database_url, folder, interval, settings.backup_keep)
