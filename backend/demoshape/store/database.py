"""Engine and session set-up: SQLite by default (WAL, foreign keys, busy timeout), or PostgreSQL.

Writes on SQLite start with ``BEGIN IMMEDIATE`` so that a writer never fails upgrading a read
lock, and the writers of one process queue on a lock (a hand-off in microseconds) rather than
on SQLite's busy handler, which sleeps in steps of milliseconds.

The design and its trade-offs: ``docs/design/store-database.md``.
"""

from __future__ import annotations

import os
import threading
from collections.abc import Iterator
from contextlib import AbstractContextManager, contextmanager, nullcontext, suppress
from pathlib import Path
from typing import Any

from sqlalchemy import Engine, create_engine, event
from sqlalchemy.engine import ExceptionContext, make_url
from sqlalchemy.orm import Session, sessionmaker

BUSY_TIMEOUT_MS = 10_000
# Connections each PostgreSQL engine keeps, and how many more it opens under load (the app
# has two engines; uvicorn runs up to 40 request threads).
PG_POOL_SIZE = 10
PG_MAX_OVERFLOW = 10


def sqlite_file(url: str) -> Path | None:
    """The database file of a SQLite URL (``None`` for other databases or in-memory)."""
    parsed = make_url(url)
    if parsed.get_backend_name() != "sqlite" or parsed.database in (None, "", ":memory:"):
        return None
    return Path(parsed.database)


def _tighten(path: Path, mode: int) -> None:
    # Another user's file or folder (a bind mount, say) keeps its owner's choice: chmod would
    # fail and stop the server.
    if path.stat().st_uid == os.getuid():
        path.chmod(mode)


def private_dir(path: Path) -> None:
    """Create ``path`` (and its parents) if missing; ``path`` itself becomes 0700."""
    path.mkdir(parents=True, exist_ok=True, mode=0o700)
    _tighten(path, 0o700)


_CREATING = threading.Lock()


def private_file(path: Path) -> None:
    """Create ``path`` empty (0600) if missing, else make it 0600 by ``chmod``, whatever the
    umask; a file that exists is never opened (module docstring: POSIX locks)."""
    # The lock is held until the new file's descriptor is closed: a connection of this process
    # that found the file only just created opens it after that close, not before.
    with _CREATING, suppress(FileExistsError):
        os.close(os.open(path, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o600))
    _tighten(path, 0o600)


def private_database(database: Path) -> None:
    """The SQLite file and any ``-wal``/``-shm`` beside it made 0600 (created if missing)."""
    if not database.parent.is_dir():
        private_dir(database.parent)
    private_file(database)
    for suffix in ("-wal", "-shm"):
        beside = database.with_name(database.name + suffix)
        if beside.exists():
            _tighten(beside, 0o600)


_MALFORMED = ("SQLITE_CORRUPT", "SQLITE_NOTADB")


def is_malformed(error: BaseException) -> bool:
    """Whether a driver's error is SQLite reporting the database file malformed (corrupt)."""
    name = str(getattr(error, "sqlite_errorname", ""))
    return name.startswith(_MALFORMED) or "malformed" in str(error)


def _sqlite_engine(url: str, begin: str, synchronous: str) -> Engine:
    database = sqlite_file(url)
    engine = create_engine(url, connect_args={"timeout": BUSY_TIMEOUT_MS / 1000})

    @event.listens_for(engine, "do_connect")
    def _private(*_args: Any) -> None:
        # Before SQLite opens (or creates) the file: an engine that never connects creates none.
        if database is not None:
            private_database(database)

    @event.listens_for(engine, "connect")
    def _on_connect(dbapi_connection: Any, _record: Any) -> None:
        # Let SQLAlchemy's "begin" event below issue BEGIN, not the driver.
        dbapi_connection.isolation_level = None
        cursor = dbapi_connection.cursor()
        cursor.execute("PRAGMA journal_mode=WAL")
        cursor.execute(f"PRAGMA synchronous={synchronous}")
        cursor.execute("PRAGMA foreign_keys=ON")
        # Deleted content is overwritten with zeros, so an erasure leaves none of it behind.
        cursor.execute("PRAGMA secure_delete=ON")
        cursor.execute(f"PRAGMA busy_timeout={BUSY_TIMEOUT_MS}")
        # Checkpoints run in the background (demoshape.store.checkpoint), not in a commit.
        cursor.execute("PRAGMA wal_autocheckpoint=0")
        cursor.close()

    @event.listens_for(engine, "begin")
    def _on_begin(connection: Any) -> None:
        connection.exec_driver_sql(begin)

    return engine


def _postgres_engine(url: str) -> Engine:
    return create_engine(
        url,
        pool_pre_ping=True,
        pool_size=PG_POOL_SIZE,
        max_overflow=PG_MAX_OVERFLOW,
        isolation_level="READ COMMITTED",
    )


def is_sqlite(url: str) -> bool:
    """Whether ``url`` names a SQLite database."""
    return make_url(url).get_backend_name() == "sqlite"


def make_engine(url: str, *, for_writes: bool, synchronous: str = "NORMAL") -> Engine:
    """An engine for ``url``; on SQLite, ``for_writes`` takes the write lock at BEGIN."""
    if synchronous not in ("NORMAL", "FULL"):
        raise ValueError("synchronous is NORMAL or FULL")
    if is_sqlite(url):
        return _sqlite_engine(url, "BEGIN IMMEDIATE" if for_writes else "BEGIN", synchronous)
    if make_url(url).get_backend_name() == "postgresql":
        return _postgres_engine(url)
    return create_engine(url, pool_pre_ping=True)


class Database:
    """The application's engines: one for read transactions, one for write transactions.

    ``embedded`` is true for SQLite: the database is a file of this machine, with no network
    round trip per statement.
    """

    def __init__(self, url: str, synchronous: str = "NORMAL") -> None:
        self.url = url
        self.embedded = is_sqlite(url)
        self.read_engine = make_engine(url, for_writes=False, synchronous=synchronous)
        self.write_engine = make_engine(url, for_writes=True, synchronous=synchronous)
        self._write_lock: AbstractContextManager[object] = (
            threading.Lock() if self.embedded else nullcontext()
        )
        self._reads = sessionmaker(self.read_engine, expire_on_commit=False)
        self._writes = sessionmaker(self.write_engine, expire_on_commit=False)
        self.malformed: str | None = None
        """What SQLite said the first time a statement found the file malformed (``None``:
        never); kept until the process ends, as only a restore mends the file."""
        for engine in (self.read_engine, self.write_engine):
            event.listen(engine, "handle_error", self._note_corruption)

    def _note_corruption(self, context: ExceptionContext) -> None:
        error = context.original_exception
        if self.malformed is None and is_malformed(error):
            self.malformed = str(error).strip().splitlines()[0]

    @contextmanager
    def reading(self) -> Iterator[Session]:
        """A session for reads only; its transaction is rolled back when it closes."""
        with self._reads() as session:
            yield session

    @contextmanager
    def writing(self) -> Iterator[Session]:
        """A write transaction, committed when the block ends without an exception."""
        with self._write_lock, self._writes() as session, session.begin():
            yield session

    def dispose(self) -> None:
        """Close every pooled connection."""
        self.read_engine.dispose()
        self.write_engine.dispose()
