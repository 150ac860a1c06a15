"""Back up the configured database, or restore it from a backup (the store does the copying).

A backup is safe while the server runs; a restore checks the file first and migrates the
result to head (see :mod:`demoshape.store.backup`).
"""

from __future__ import annotations

from pathlib import Path

from demoshape.settings import Settings
from demoshape.store import backup as store_backup

BackupError = store_backup.BackupError
"""A backup or restore that cannot go ahead: a bad file, a busy or non-empty database."""


def back_up(settings: Settings, target: Path) -> store_backup.BackupResult:
    """Back up ``settings``' database to ``target`` (replaced atomically)."""
    return store_backup.backup(settings.database_url, target)


def restore(settings: Settings, source: Path, *, force: bool) -> store_backup.BackupResult:
    """Replace ``settings``' database with the backup ``source``, then migrate it to head."""
    return store_backup.restore(settings.database_url, source, force=force)
