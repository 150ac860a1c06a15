"""The health of what keeps the data: free disk, the WAL checkpoints, the scheduled backups.

Each check reads state that is already there (a ``statvfs``, ``os.access``, the background
threads' last outcomes, the backups folder's listing): a poll writes nothing and opens no
database file. A check fails as a warning while the server still stores everything (low disk,
a checkpoint failing and retried, a backup overdue) and as critical only when the database
cannot be written at all (the disk full, the file read-only) or SQLite reports it malformed.
A worker of ``serve --workers`` runs neither thread: it judges the backups by the folder alone.
"""

from __future__ import annotations

import logging
import os
import shutil
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from datetime import datetime, timedelta
from pathlib import Path
from typing import Literal, Protocol

from demoshape.settings import Settings
from demoshape.store.backup_files import BackupFile, backup_folder, listed
from demoshape.store.backup_schedule import BackupScheduler, ScheduleState
from demoshape.store.checkpoint import CheckpointState, WalCheckpointer
from demoshape.store.database import sqlite_file

DISK_LOW_BYTES = 512 * 2**20
"""Below this much free space (for the server's user) the ``disk`` check warns."""
DISK_FULL_BYTES = 2**20
"""Below this much the database cannot take a write: the ``disk`` check is critical."""
Severity = Literal["critical", "degraded", "warning"]
_log = logging.getLogger("demoshape.health")


@dataclass(frozen=True)
class Check:
    """One check: whether it passed, what was found, and how bad a failure is."""

    ok: bool
    detail: str
    severity: Severity = "critical"


class DiskUsage(Protocol):
    """What ``shutil.disk_usage`` answers, as far as the checks read it."""

    @property
    def free(self) -> int:
        """Bytes free for the server's user."""


@dataclass(frozen=True)
class StorageWatch:
    """Where the data lives and the server's background threads' states (``None``: not run
    by this process); ``backup_interval_s`` 0 means no schedule."""

    data_dir: Path
    database_file: Path | None
    backup_folder: Path
    backup_interval_s: int
    checkpoint: Callable[[], CheckpointState] | None = None
    schedule: Callable[[], ScheduleState] | None = None
    disk_usage: Callable[[Path], DiskUsage] = shutil.disk_usage


def storage_watch(
    settings: Settings,
    checkpointer: WalCheckpointer | None = None,
    scheduler: BackupScheduler | None = None,
) -> StorageWatch:
    """What the health checks watch for ``settings``, with the threads this process runs."""
    return StorageWatch(
        data_dir=settings.data_dir,
        database_file=sqlite_file(settings.database_url),
        backup_folder=backup_folder(settings.data_dir),
        backup_interval_s=settings.backup_every_s,
        checkpoint=None if checkpointer is None else lambda: checkpointer.state,
        schedule=None if scheduler is None else lambda: scheduler.state,
    )


def _mib(size: int) -> str:
    return f"{size / 2**20:.0f} MiB"


def disk_check(watch: StorageWatch) -> Check:
    """Free space where the database and the data folder are, and whether the database file
    and its folder can be written (a read-only file fails every write)."""
    places = [watch.data_dir]
    if watch.database_file is not None:
        places.insert(0, watch.database_file.parent)
        for path in (watch.database_file, watch.database_file.parent):
            if path.exists() and not os.access(path, os.W_OK):
                return Check(False, f"{path} is not writable: the database cannot be written")
    free = min((watch.disk_usage(place).free, str(place)) for place in places if place.exists())
    if free[0] < DISK_FULL_BYTES:
        return Check(False, f"{_mib(free[0])} free on {free[1]}: the disk is full")
    if free[0] < DISK_LOW_BYTES:
        low = f"{_mib(free[0])} free on {free[1]}, below {_mib(DISK_LOW_BYTES)}"
        return Check(False, low, "warning")
    return Check(True, f"{_mib(free[0])} free")


def checkpoint_check(state: CheckpointState, wal_bytes: int) -> Check:
    """The WAL checkpoints: failing (retried: a warning), or folding, held back by readers
    or not (no failure)."""
    size = f"the WAL holds {_mib(wal_bytes)}"
    if state.failures:
        since = "" if state.failing_since is None else f" since {state.failing_since:%H:%M:%S}Z"
        detail = f"{state.failures} failed in a row{since} ({state.error}); retried; {size}"
        return Check(False, detail, "warning")
    if state.held_back:
        return Check(True, f"{state.held_back} WAL frames wait for readers to finish; {size}")
    return Check(True, f"folded; {size}")


def corruption_check(
    malformed: str | None, checkpoint: CheckpointState | None, schedule: ScheduleState | None
) -> Check | None:
    """A critical ``database`` check when a statement (``malformed``: what SQLite said), a
    checkpoint or the check of a scheduled backup's copy found the file malformed."""
    if malformed is None and checkpoint is not None and checkpoint.error_kind == "corrupt":
        malformed = checkpoint.error if checkpoint.failures else None
    if malformed is None and schedule is not None and schedule.error is not None:
        malformed = schedule.error if "malformed" in schedule.error else None
    if malformed is None:
        return None
    return Check(False, f"SQLite reports the database file malformed ({malformed})")


def backups_check(watch: StorageWatch, found: Sequence[BackupFile], now: datetime) -> Check:
    """The schedule: off, failing, overdue (none within two intervals) or on time."""
    if watch.backup_interval_s == 0:
        return Check(True, "scheduled backups are off (DEMOSHAPE_BACKUP_INTERVAL_S=0)")
    state = watch.schedule() if watch.schedule is not None else None
    if state is not None and state.error is not None:
        since = f"{state.failing_since:%Y-%m-%d %H:%M:%S}Z" if state.failing_since else "now"
        return Check(False, f"backups fail since {since}: {state.error}", "warning")
    scheduled = [item for item in found if item.kind == "scheduled"]
    if not scheduled:
        if state is not None and state.last is None:
            return Check(True, "the first scheduled backup is under way")
        return Check(False, f"no scheduled backup in {watch.backup_folder}", "warning")
    newest = scheduled[-1]
    if now - newest.taken_at > timedelta(seconds=2 * watch.backup_interval_s):
        late = f"the newest backup, {newest.path.name}, is older than two intervals"
        return Check(False, late, "warning")
    return Check(True, f"{len(scheduled)} scheduled backups, the newest {newest.path.name}")


def backups_listed(watch: StorageWatch) -> list[BackupFile]:
    """The backups in the server's folder, oldest first."""
    return listed(watch.backup_folder)


def wal_bytes(database_file: Path) -> int:
    """The size of the database's ``-wal`` file (0 when there is none)."""
    try:
        return database_file.with_name(database_file.name + "-wal").stat().st_size
    except FileNotFoundError:
        return 0


def log_corruption(detail: str, found: Sequence[BackupFile]) -> None:
    """One error line saying what to do about a malformed database."""
    newest = f" (the newest of the server's own: {found[-1].path})" if found else ""
    _log.error(
        "the database is malformed: %s; stop the server and restore the last backup with "
        "'demoshape restore --force FILE'%s",
        detail,
        newest,
    )
