"""Background WAL checkpoints for SQLite, so that no request pays for one.

SQLite's automatic checkpoint runs inside whichever commit crosses 1000 WAL pages, adding its
fsyncs to that request. The app turns it off (``wal_autocheckpoint=0`` on its connections) and
runs a passive checkpoint from this thread every ``interval_s`` instead; a passive checkpoint
never blocks readers or writers.
"""

from __future__ import annotations

import sqlite3
import threading
from pathlib import Path

from demoshape.store.database import BUSY_TIMEOUT_MS

CHECKPOINTS = threading.Lock()
"""Held by every checkpoint this process runs (the passive ones here, an erasure's truncating
one): two at once on separate connections can fail with a disk I/O error."""


def checkpoint_once(database: Path, mode: str = "PASSIVE") -> tuple[int, int, int]:
    """One checkpoint (``PASSIVE`` or ``TRUNCATE``): (busy, WAL frames, frames checkpointed),
    as SQLite reports."""
    with CHECKPOINTS:
        connection = sqlite3.connect(database, timeout=BUSY_TIMEOUT_MS / 1000)
        try:
            row = connection.execute(f"PRAGMA wal_checkpoint({mode})").fetchone()
        finally:
            connection.close()
    return int(row[0]), int(row[1]), int(row[2])


class WalCheckpointer:
    """A daemon thread that checkpoints ``database`` every ``interval_s`` until stopped."""

    def __init__(self, database: Path, interval_s: float = 1.0) -> None:
        self.database = database
        self.interval_s = interval_s
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, name="wal-checkpoint", daemon=True)

    def start(self) -> None:
        """Start checkpointing."""
        self._thread.start()

    def stop(self) -> None:
        """Stop after a last checkpoint."""
        self._stop.set()
        self._thread.join(timeout=10)

    def _run(self) -> None:
        while not self._stop.wait(self.interval_s):
            checkpoint_once(self.database)
        checkpoint_once(self.database)
