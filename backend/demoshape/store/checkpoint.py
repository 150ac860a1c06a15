"""Background WAL checkpoints for SQLite, so that no request pays for one, retried after errors.

SQLite's automatic checkpoint runs inside whichever commit crosses 1000 WAL pages, adding its
fsyncs to that request. The app turns it off (``wal_autocheckpoint=0`` on its connections) and
runs a passive checkpoint from this thread every ``interval_s`` instead; a passive checkpoint
never blocks readers or writers. One held back by a reader (a backup or an export reading)
folds what it can and is no failure: the rest waits for the next one.

A checkpoint that fails (disk full, permissions, I/O) is retried with a doubling back-off up to
``MAX_BACKOFF_S``; the thread never stops on an error, and :attr:`WalCheckpointer.state` says
since when it fails and why, for the health checks. The price of the back-off: after a long
failure the WAL is folded up to a minute after the cause is gone.
"""

from __future__ import annotations

import sqlite3
import threading
from collections.abc import Callable
from dataclasses import dataclass, replace
from datetime import datetime
from pathlib import Path
from typing import Literal

from demoshape.store.database import BUSY_TIMEOUT_MS, is_malformed
from demoshape.store.types import utc_now

CHECKPOINTS = threading.Lock()
"""Held by every checkpoint this process runs (the passive ones here, an erasure's truncating
one): two at once on separate connections can fail with a disk I/O error."""

MAX_BACKOFF_S = 60.0
ErrorKind = Literal["disk", "corrupt", "other"]
_DISK_ERRORS = ("SQLITE_FULL", "SQLITE_IOERR", "SQLITE_READONLY", "SQLITE_CANTOPEN")


def checkpoint_once(
    database: Path, mode: str = "PASSIVE", busy_timeout_s: float = BUSY_TIMEOUT_MS / 1000
) -> tuple[int, int, int]:
    """One checkpoint (``PASSIVE`` or ``TRUNCATE``): (busy, WAL frames, frames checkpointed),
    as SQLite reports; ``busy_timeout_s`` is how long it waits for other connections' locks."""
    with CHECKPOINTS:
        connection = sqlite3.connect(database, timeout=busy_timeout_s)
        try:
            row = connection.execute(f"PRAGMA wal_checkpoint({mode})").fetchone()
        finally:
            connection.close()
    return int(row[0]), int(row[1]), int(row[2])


def error_kind(exc: BaseException) -> ErrorKind:
    """What a failed SQLite call says of the file: ``disk`` (full, I/O, read-only), ``corrupt``
    (SQLite reports the file malformed) or ``other``."""
    if is_malformed(exc):
        return "corrupt"
    if str(getattr(exc, "sqlite_errorname", "")).startswith(_DISK_ERRORS) or isinstance(
        exc, OSError
    ):
        return "disk"
    return "other"


@dataclass(frozen=True)
class CheckpointState:
    """The checkpointer's last outcome: ``failures`` in a row since ``failing_since`` (none:
    the last one succeeded), the last error and its kind, and the WAL's frames as the last
    successful checkpoint found them (``held_back``: frames readers kept it from folding)."""

    attempts: int = 0
    failures: int = 0
    failing_since: datetime | None = None
    error: str | None = None
    error_kind: ErrorKind | None = None
    wal_frames: int = 0
    held_back: int = 0


def next_delay(interval_s: float, failures: int) -> float:
    """The wait before the next checkpoint: ``interval_s``, doubled per failure in a row, at
    most :data:`MAX_BACKOFF_S`."""
    if failures == 0:
        return interval_s
    return min(MAX_BACKOFF_S, interval_s * 2.0 ** min(failures, 32))


class WalCheckpointer:
    """A daemon thread that checkpoints ``database`` every ``interval_s`` until stopped.

    ``checkpoint`` and ``clock`` are the checkpoint call and the wall clock (injected by the
    tests); :meth:`attempt` runs one iteration of the loop.
    """

    def __init__(
        self,
        database: Path,
        interval_s: float = 1.0,
        checkpoint: Callable[[Path], tuple[int, int, int]] = checkpoint_once,
        clock: Callable[[], datetime] = utc_now,
    ) -> None:
        self.database = database
        self.interval_s = interval_s
        self._checkpoint = checkpoint
        self._clock = clock
        self._state = CheckpointState()
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, name="wal-checkpoint", daemon=True)

    @property
    def state(self) -> CheckpointState:
        """The last outcome (replaced whole by each attempt, so a read is never torn)."""
        return self._state

    def start(self) -> None:
        """Start checkpointing."""
        self._thread.start()

    def stop(self) -> None:
        """Stop after a last checkpoint."""
        self._stop.set()
        self._thread.join(timeout=10)

    def attempt(self) -> float:
        """One checkpoint; the seconds to wait before the next."""
        state = replace(self._state, attempts=self._state.attempts + 1)
        try:
            _busy, frames, done = self._checkpoint(self.database)
        except (sqlite3.Error, OSError) as exc:
            state = replace(
                state,
                failures=state.failures + 1,
                failing_since=state.failing_since or self._clock(),
                error=f"{getattr(exc, 'sqlite_errorname', type(exc).__name__)}: {exc}",
                error_kind=error_kind(exc),
            )
        else:
            state = CheckpointState(
                attempts=state.attempts, wal_frames=max(frames, 0), held_back=max(frames - done, 0)
            )
        self._state = state
        return next_delay(self.interval_s, state.failures)

    def _run(self) -> None:
        delay = self.interval_s
        while not self._stop.wait(delay):
            delay = self.attempt()
        self.attempt()
