"""The server's own backups in ``DATA_DIR/backups``: named by their time, listed, pruned.

Each file is a whole, checked copy made by :func:`demoshape.store.backup.backup` (SQLite's
online backup, or ``pg_dump``), 0600 in a 0700 folder. A scheduled backup is
``demoshape-<UTC time>.db`` (``.dump`` on PostgreSQL); one taken before migrations is
``demoshape-<UTC time>-before-<revision>.db`` and is never pruned, so the way back from an
upgrade stays until the lab deletes it. Pruning keeps the newest ``keep`` scheduled backups and
runs only after a new one was taken and checked, so a failing backup never costs a good one.
The names carry the time, so the schedule survives restarts; the price is that a wall clock
stepped back can give a new backup a name older than the last one (it is then pruned first).
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from datetime import UTC, datetime
from pathlib import Path
from typing import Literal

from demoshape.store.backup import BackupResult, backup
from demoshape.store.database import private_dir

FOLDER = "backups"
_NAME = re.compile(r"^demoshape-(\d{8}T\d{6}Z)(?:-(\d+))?(?:-before-([\w.]+))?\.(db|dump)$")
_STAMP = "%Y%m%dT%H%M%SZ"
Kind = Literal["scheduled", "before-migration"]


@dataclass(frozen=True)
class BackupFile:
    """One backup in the folder: its file, when it was taken, why, and its size."""

    path: Path
    taken_at: datetime
    kind: Kind
    size_bytes: int
    before_revision: str | None = None


def backup_folder(data_dir: Path) -> Path:
    """The folder of the server's own backups under the data folder."""
    return data_dir / FOLDER


def listed(folder: Path) -> list[BackupFile]:
    """The backups in ``folder``, oldest first (other files are ignored)."""
    if not folder.is_dir():
        return []
    found = []
    for path in folder.iterdir():
        parsed = _NAME.match(path.name)
        if parsed is None or not path.is_file():
            continue
        stamp, _, before, _ = parsed.groups()
        found.append(
            BackupFile(
                path=path,
                taken_at=datetime.strptime(stamp, _STAMP).replace(tzinfo=UTC),
                kind="scheduled" if before is None else "before-migration",
                size_bytes=path.stat().st_size,
                before_revision=before,
            )
        )
    return sorted(found, key=lambda item: (item.taken_at, item.path.name))


def take(
    url: str, folder: Path, taken_at: datetime, before_revision: str | None = None
) -> tuple[BackupFile, BackupResult]:
    """Back up the database at ``url`` into ``folder`` (created 0700), checked, as of
    ``taken_at``; ``before_revision`` marks a backup taken before migrating to it."""
    private_dir(folder)
    taken_at = taken_at.astimezone(UTC).replace(microsecond=0)  # as the name says it
    path = _free_name(folder, taken_at, before_revision, _suffix(url))
    result = backup(url, path)
    stat = path.stat()
    kind: Kind = "scheduled" if before_revision is None else "before-migration"
    return BackupFile(path, taken_at, kind, stat.st_size, before_revision), result


def prune(folder: Path, keep: int) -> list[Path]:
    """Delete the oldest scheduled backups beyond the newest ``keep``; the files deleted."""
    scheduled = [item for item in listed(folder) if item.kind == "scheduled"]
    doomed = scheduled[: max(0, len(scheduled) - keep)]
    for item in doomed:
        item.path.unlink(missing_ok=True)
    return [item.path for item in doomed]


def _suffix(url: str) -> str:
    return "db" if url.startswith("sqlite") else "dump"


def _free_name(folder: Path, taken_at: datetime, before: str | None, suffix: str) -> Path:
    """A name for a backup at ``taken_at`` that no file in ``folder`` has yet."""
    stamp = taken_at.strftime(_STAMP)
    tail = "" if before is None else f"-before-{before}"
    path = folder / f"demoshape-{stamp}{tail}.{suffix}"
    counter = 1
    while path.exists():
        path = folder / f"demoshape-{stamp}-{counter}{tail}.{suffix}"
        counter += 1
    return path
