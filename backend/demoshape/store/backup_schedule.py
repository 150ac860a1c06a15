"""Backups on a schedule, taken by the server's own thread, off the request path.

Every ``interval_s`` the thread backs the database up into the backups folder (see
:mod:`demoshape.store.backup_files`), checks the copy and only then prunes the oldest beyond
``keep``. The first one is due at start when the newest scheduled backup on disk is older than
``interval_s`` (or there is none), so restarts neither skip nor repeat one; after that the
schedule runs on the monotonic clock, so a wall-clock step neither bunches nor stalls it. A
failed backup is retried after a tenth of the interval (at least a minute), and
:attr:`BackupScheduler.state` says why for the health checks. A SQLite backup holds a read
transaction while it copies, which only holds the WAL checkpoint back.
"""

from __future__ import annotations

import threading
from collections.abc import Callable
from dataclasses import dataclass
from datetime import datetime
from pathlib import Path

from demoshape.store.backup import BackupError
from demoshape.store.backup_files import BackupFile, listed, prune, take
from demoshape.store.types import utc_now

MIN_RETRY_S = 60.0


@dataclass(frozen=True)
class ScheduleState:
    """The last scheduled backup's outcome: the file taken, or the error and since when
    backups fail (``None`` once one succeeds), and the files pruned after it."""

    last: BackupFile | None = None
    error: str | None = None
    failing_since: datetime | None = None
    pruned: tuple[Path, ...] = ()


def first_delay(newest: datetime | None, now: datetime, interval_s: float) -> float:
    """Seconds until the first backup: none on disk or the newest too old, at once; else what
    remains of the interval since the newest (never more than one interval: a newest dated
    in the future by a clock step back does not postpone it)."""
    if newest is None:
        return 0.0
    age = (now - newest).total_seconds()
    return min(interval_s, max(0.0, interval_s - age))


class BackupScheduler:
    """A daemon thread taking a checked backup of ``url`` into ``folder`` every ``interval_s``
    and keeping the newest ``keep``; ``clock`` is the wall clock that names the files."""

    def __init__(
        self,
        url: str,
        folder: Path,
        interval_s: float,
        keep: int,
        clock: Callable[[], datetime] = utc_now,
    ) -> None:
        if interval_s <= 0 or keep < 1:
            raise ValueError("a schedule needs a positive interval and keeps at least one")
        self.url = url
        self.folder = folder
        self.interval_s = interval_s
        self.keep = keep
        self._clock = clock
        self._state = ScheduleState()
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, name="backups", daemon=True)

    @property
    def state(self) -> ScheduleState:
        """The last outcome (replaced whole by each backup, so a read is never torn)."""
        return self._state

    def start(self) -> None:
        """Start the schedule."""
        self._thread.start()

    def stop(self) -> None:
        """Stop; a backup under way is finished first (its file is never half-written)."""
        self._stop.set()
        self._thread.join(timeout=600)

    def attempt(self) -> float:
        """Take one backup and prune after it; the seconds to wait before the next."""
        now = self._clock()
        try:
            taken, _result = take(self.url, self.folder, now)
        except (BackupError, OSError) as exc:
            since = self._state.failing_since or now
            self._state = ScheduleState(self._state.last, str(exc), since)
            return max(MIN_RETRY_S, self.interval_s / 10)
        self._state = ScheduleState(taken, pruned=tuple(prune(self.folder, self.keep)))
        return self.interval_s

    def _run(self) -> None:
        scheduled = [item for item in listed(self.folder) if item.kind == "scheduled"]
        newest = scheduled[-1].taken_at if scheduled else None
        delay = first_delay(newest, self._clock(), self.interval_s)
        while not self._stop.wait(delay):
            delay = self.attempt()
