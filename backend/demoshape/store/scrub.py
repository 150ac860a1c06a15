"""Scrubbing an erasure's traces out of the database's files: SQLite's WAL, PostgreSQL's tables.

The design and its trade-offs: ``docs/design/store-scrub.md``.
"""

from __future__ import annotations

import sqlite3
import time
from collections.abc import Iterable
from pathlib import Path

from sqlalchemy import Engine, text
from sqlalchemy.exc import DBAPIError

from demoshape.store.checkpoint import checkpoint_once

SCRUB_WAIT_S = 2.0
"""How long :func:`truncate_wal` keeps trying while a reader holds the log."""
RETRY_S = 0.05
INSUFFICIENT_PRIVILEGE = "42501"


def truncate_wal(database: Path, wait_s: float = SCRUB_WAIT_S) -> bool:
    """Checkpoint the whole WAL into ``database`` and truncate it; ``False`` if a reader of the
    log still held it after ``wait_s`` seconds (the log's old frames then stay until a later
    truncation, or until the log is reused)."""
    deadline = time.monotonic() + wait_s
    while not _truncate_once(database):
        if time.monotonic() >= deadline:
            return False
        time.sleep(RETRY_S)
    return True


def _truncate_once(database: Path) -> bool:
    try:
        busy, _frames, _done = checkpoint_once(database, "TRUNCATE", busy_timeout_s=0.0)
    except sqlite3.OperationalError:
        return False
    return busy == 0


def vacuum_full(engine: Engine, tables: Iterable[str]) -> bool:
    """``VACUUM (FULL)`` each of ``tables``, then ``CHECKPOINT``; ``False`` when the server
    refused the checkpoint (it needs a superuser or the ``pg_checkpoint`` role): the old files
    then go at the server's next checkpoint of its own."""
    with engine.connect() as connection:
        connection = connection.execution_options(isolation_level="AUTOCOMMIT")
        quote = connection.dialect.identifier_preparer.quote
        for table in tables:
            connection.execute(text(f"VACUUM (FULL) {quote(table)}"))
        try:
            connection.execute(text("CHECKPOINT"))
        except DBAPIError as exc:
            if getattr(exc.orig, "sqlstate", None) == INSUFFICIENT_PRIVILEGE:
                return False
            raise
    return True
