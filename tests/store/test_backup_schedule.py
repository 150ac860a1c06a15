"""The server's own backups: named by time, checked before the oldest beyond ``keep`` are
pruned, never pruned after a failure, and due at start only when the newest is old."""

from __future__ import annotations

import sqlite3
import stat
from contextlib import closing
from datetime import UTC, datetime, timedelta
from pathlib import Path

from demoshape.store.backup_files import listed, take
from demoshape.store.backup_schedule import BackupScheduler, first_delay
from demoshape.store.database import Database
from demoshape.store.migrate import upgrade
from demoshape.store.models import Study
from support.clocks import Clock

HOUR = 3600.0


def _database(folder: Path, studies: int = 3) -> str:
    url = f"sqlite:///{folder / 'demoshape.db'}"
    upgrade(url)
    database = Database(url)
    with database.writing() as session:
        for k in range(studies):
            session.add(Study(name=f"study {k}", created_at=datetime.now(UTC)))
    database.dispose()
    return url


def test_the_newest_backups_are_kept_and_a_pre_migration_one_never_pruned(
    tmp_path: Path,
) -> None:
    url = _database(tmp_path)
    folder = tmp_path / "backups"
    clock = Clock()
    take(url, folder, clock(), before_revision="0014")
    scheduler = BackupScheduler(url, folder, HOUR, keep=3, clock=clock)
    for _ in range(5):
        clock.advance(HOUR)
        assert scheduler.attempt() == HOUR
    found = listed(folder)
    scheduled = [item for item in found if item.kind == "scheduled"]
    assert [item.taken_at for item in scheduled] == [
        Clock().now + timedelta(hours=h) for h in (3, 4, 5)
    ]
    assert [item.before_revision for item in found if item.kind != "scheduled"] == ["0014"]
    assert len(scheduler.state.pruned) == 1  # the fifth pruned the second
    for item in found:
        assert stat.S_IMODE(item.path.stat().st_mode) == 0o600
        with closing(sqlite3.connect(f"{item.path.as_uri()}?mode=ro", uri=True)) as copy:
            assert copy.execute("SELECT count(*) FROM studies").fetchone() == (3,)


def _damage(database: Path, table: str) -> None:
    """Garbage over ``table``'s root page (no connection of this process is open on it)."""
    with closing(sqlite3.connect(database)) as connection:
        page_size = connection.execute("PRAGMA page_size").fetchone()[0]
        query = "SELECT rootpage FROM sqlite_master WHERE name = ?"
        root = connection.execute(query, (table,)).fetchone()[0]
        connection.execute("PRAGMA wal_checkpoint(TRUNCATE)")
    with database.open("r+b") as handle:
        handle.seek((root - 1) * page_size)
        handle.write(b"\xa5" * page_size)


def test_a_failed_backup_prunes_nothing_and_says_why_until_one_succeeds(tmp_path: Path) -> None:
    url = _database(tmp_path)
    folder = tmp_path / "backups"
    clock = Clock()
    scheduler = BackupScheduler(url, folder, HOUR, keep=1, clock=clock)
    scheduler.attempt()
    good = listed(folder)
    assert len(good) == 1

    _damage(tmp_path / "demoshape.db", "studies")
    clock.advance(HOUR)
    assert scheduler.attempt() == 360.0  # a tenth of the interval
    state = scheduler.state
    assert state.error is not None and "malformed" in state.error
    assert state.failing_since == clock()
    assert listed(folder) == good  # the damaged copy is not kept, the good one not pruned
    assert state.last == good[0]


def test_the_first_backup_is_due_when_the_newest_is_an_interval_old() -> None:
    now = datetime(2026, 5, 4, 9, 0, tzinfo=UTC)
    assert first_delay(None, now, HOUR) == 0.0
    assert first_delay(now - timedelta(hours=2), now, HOUR) == 0.0
    assert first_delay(now - timedelta(minutes=15), now, HOUR) == 45 * 60
    # A newest dated in the future (a wall clock stepped back) waits one interval at most.
    assert first_delay(now + timedelta(days=1), now, HOUR) == HOUR
