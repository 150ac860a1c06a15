"""The WAL checkpointer never dies on an error: it retries with back-off and says why it fails;
a checkpoint only held back by a reader is no failure."""

from __future__ import annotations

import sqlite3
import time
from collections.abc import Callable
from contextlib import closing
from datetime import UTC, datetime
from pathlib import Path

from sqlalchemy import text

from demoshape.store.checkpoint import MAX_BACKOFF_S, WalCheckpointer, error_kind, next_delay
from demoshape.store.database import Database
from demoshape.store.migrate import upgrade
from demoshape.store.models import Study
from support.clocks import Clock


def _database(folder: Path) -> Database:
    url = f"sqlite:///{folder / 'demoshape.db'}"
    upgrade(url)
    return Database(url)


def _write_studies(database: Database, count: int, prefix: str) -> None:
    with database.writing() as session:
        for k in range(count):
            session.add(Study(name=f"{prefix}{k}", created_at=datetime.now(UTC)))


def _until(condition: Callable[[], bool], timeout_s: float = 30.0) -> None:
    deadline = time.monotonic() + timeout_s
    while not condition():
        assert time.monotonic() < deadline, "the condition never held"
        time.sleep(0.01)


def test_the_back_off_doubles_per_failure_up_to_a_minute() -> None:
    assert [next_delay(1.0, n) for n in range(8)] == [1, 2, 4, 8, 16, 32, MAX_BACKOFF_S, 60]
    assert next_delay(1.0, 10_000) == MAX_BACKOFF_S


def test_a_failing_checkpoint_is_retried_and_its_recovery_clears_the_failure(
    tmp_path: Path,
) -> None:
    clock = Clock()
    folder = tmp_path / "not-yet"
    checkpointer = WalCheckpointer(folder / "demoshape.db", interval_s=1.0, clock=clock)
    first_failure = clock()
    delays = []
    for _ in range(3):
        delays.append(checkpointer.attempt())  # SQLite cannot open a file in a missing folder
        clock.advance(5)
    state = checkpointer.state
    assert delays == [2.0, 4.0, 8.0]
    assert state.failures == 3 and state.failing_since == first_failure
    assert state.error is not None and "unable to open database file" in state.error
    assert state.error_kind == "disk"

    folder.mkdir()
    database = _database(folder)
    _write_studies(database, 20, "s")
    assert checkpointer.attempt() == 1.0
    assert checkpointer.state.failures == 0 and checkpointer.state.error is None
    assert checkpointer.state.wal_frames > 0 and checkpointer.state.held_back == 0
    database.dispose()


def test_the_thread_outlives_its_errors(tmp_path: Path) -> None:
    folder = tmp_path / "later"
    checkpointer = WalCheckpointer(folder / "demoshape.db", interval_s=0.01)
    checkpointer.start()
    try:
        _until(lambda: checkpointer.state.failures >= 2)
        folder.mkdir()
        database = _database(folder)
        _write_studies(database, 5, "s")
        _until(lambda: checkpointer.state.failures == 0 and checkpointer.state.wal_frames > 0)
        database.dispose()
    finally:
        checkpointer.stop()


def test_a_checkpoint_held_back_by_a_reader_is_no_failure(tmp_path: Path) -> None:
    database = _database(tmp_path)
    _write_studies(database, 5, "before")
    checkpointer = WalCheckpointer(tmp_path / "demoshape.db")
    checkpointer.attempt()
    with closing(sqlite3.connect(tmp_path / "demoshape.db")) as reader:
        reader.execute("BEGIN")
        reader.execute("SELECT count(*) FROM studies").fetchone()  # a read snapshot, as a backup
        _write_studies(database, 50, "during")
        checkpointer.attempt()
        reader.execute("ROLLBACK")
    state = checkpointer.state
    assert state.failures == 0
    assert state.held_back > 0
    checkpointer.attempt()
    assert checkpointer.state.held_back == 0
    with database.reading() as session:
        assert session.execute(text("SELECT count(*) FROM studies")).scalar() == 55
    database.dispose()


def test_errors_are_told_apart() -> None:
    malformed = sqlite3.DatabaseError("database disk image is malformed")
    assert error_kind(malformed) == "corrupt"
    assert error_kind(OSError(28, "No space left on device")) == "disk"
    assert error_kind(sqlite3.OperationalError("no such table: x")) == "other"
