"""Back up and restore the study database named by a URL.

SQLite: the online backup API (a consistent copy while the server runs and writes), written to
a temporary file next to the target and renamed over it, so the target is never half-written.
PostgreSQL: ``pg_dump --format=custom`` and ``pg_restore --clean --if-exists`` on the URL
without its ``+driver`` suffix; the password goes to the tools through ``PGPASSWORD``, not the
command line.

A restore checks the backup first, refuses to replace a database that holds studies unless
told to, and brings the restored schema to the newest migration.
"""

from __future__ import annotations

import os
import re
import shutil
import sqlite3
import subprocess
import tempfile
from collections.abc import Iterator
from contextlib import closing, contextmanager
from dataclasses import dataclass
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

from sqlalchemy import URL, inspect, text
from sqlalchemy.engine import make_url
from sqlalchemy.exc import DBAPIError

from demoshape.store.database import (
    BUSY_TIMEOUT_MS,
    make_engine,
    private_database,
    sqlite_file,
)
from demoshape.store.migrate import is_known, upgrade

_SQLITE_MAGIC = b"SQLite format 3\x00"
_PG_DUMP_MAGIC = b"PGDMP"
_ALEMBIC_TABLE = re.compile(r"\bTABLE \S+ alembic_version\b")
_REVISIONS = "SELECT version_num FROM alembic_version"
_UNMIGRATED = "{} has no alembic_version table (not a migrated demoshape database)"


class BackupError(Exception):
    """A backup or restore that cannot go ahead; the message says why, for the operator."""


@dataclass(frozen=True)
class BackupResult:
    """What a backup or restore did: the file, the database's dialect and its studies."""

    file: Path
    database: str
    studies: int
    replaced_studies: int | None = None
    moved_aside: Path | None = None

    def as_dict(self) -> dict[str, Any]:
        """The result as JSON-ready values."""
        result: dict[str, Any] = {
            "file": str(self.file),
            "database": self.database,
            "studies": self.studies,
        }
        if self.replaced_studies is not None:
            result["replaced_studies"] = self.replaced_studies
        if self.moved_aside is not None:
            result["moved_aside"] = str(self.moved_aside)
        return result


def backup(url: str, target: Path) -> BackupResult:
    """Copy the database at ``url`` to ``target`` (replaced atomically if it exists).

    The copy is checked as :func:`restore` checks it before it replaces ``target``.
    """
    dialect = _dialect(url)
    if not target.parent.is_dir():
        raise BackupError(f"the folder {target.parent} does not exist")
    if target.is_dir():
        raise BackupError(f"{target} is a folder: name the backup file")
    if dialect == "sqlite":
        database = _sqlite_path(url)
        if not database.is_file():
            raise BackupError(f"there is no SQLite database at {database}")
        if target.resolve() == database.resolve():
            raise BackupError("the backup file cannot be the database itself")
        with _atomic(target) as temp:
            _sqlite_copy(database, temp)
            studies = _check_sqlite_backup(temp, "the database")
    else:
        studies = study_count(url)
        with _atomic(target) as temp:
            _pg_tool("pg_dump", url, "--format=custom", f"--file={temp}")
            _check_pg_archive(temp, "the database")
    return BackupResult(target, dialect, studies)


def restore(url: str, source: Path, *, force: bool) -> BackupResult:
    """Replace the database at ``url`` with the backup ``source``, then migrate it to head.

    Raises :class:`BackupError`, leaving the database as it was, when ``source`` is not a
    readable backup for the database's dialect or when the database holds studies and
    ``force`` is false.
    """
    dialect = _dialect(url)
    if not source.is_file():
        raise BackupError(f"there is no backup file at {source}")
    database = _sqlite_path(url) if dialect == "sqlite" else None
    if database is None:
        _check_pg_archive(source, str(source))
    else:
        if database.exists() and database.samefile(source):
            raise BackupError("the backup file is the database itself")
        _check_sqlite_backup(source, str(source))
    replaced, aside = _studies_to_replace(url, database, force=force)
    if database is None:
        _pg_tool(
            "pg_restore",
            url,
            "--clean",
            "--if-exists",
            "--no-owner",
            "--no-privileges",
            "--single-transaction",
            "--exit-on-error",
            str(source),
        )
    else:
        _sqlite_restore(source, database)
    upgrade(url)
    return BackupResult(source, dialect, study_count(url), replaced, aside)


def _studies_to_replace(
    url: str, database: Path | None, *, force: bool
) -> tuple[int | None, Path | None]:
    """How many studies a restore replaces (refused without ``force`` when there are any),
    and where an unreadable database was moved.

    With ``force``, a SQLite file that cannot be read (malformed) is moved aside with its
    ``-wal`` and ``-shm`` as ``<name>.damaged-<time>`` (kept, not deleted): the restore then
    writes a new file.
    """
    try:
        replaced = study_count(url)
    except BackupError as exc:
        if database is None or not force:
            raise BackupError(f"{exc}; pass --force to replace it") from None
        return None, _move_aside(database)
    if replaced and not force:
        raise BackupError(
            f"the database already holds {replaced} "
            f"{'study' if replaced == 1 else 'studies'}; pass --force to replace it"
        )
    return replaced, None


def _move_aside(database: Path) -> Path:
    stamp = datetime.now(UTC).strftime("%Y%m%dT%H%M%SZ")
    aside = database.with_name(f"{database.name}.damaged-{stamp}")
    for suffix in ("", "-wal", "-shm"):
        path = database.with_name(database.name + suffix)
        if path.exists():
            path.rename(aside.with_name(aside.name + suffix))
    return aside


def study_count(url: str) -> int:
    """How many studies the database at ``url`` holds (0 for a new or empty database)."""
    database = sqlite_file(url)
    if database is not None and not database.is_file():
        return 0
    engine = make_engine(url, for_writes=False)
    try:
        with engine.connect() as connection:
            if not inspect(connection).has_table("studies"):
                return 0
            return int(connection.execute(text("SELECT count(*) FROM studies")).scalar_one())
    except DBAPIError as exc:
        raise BackupError(f"cannot read the database: {exc.orig}") from None
    finally:
        engine.dispose()


def _dialect(url: str) -> str:
    name = make_url(url).get_backend_name()
    if name not in ("sqlite", "postgresql"):
        raise BackupError(f"backups support SQLite and PostgreSQL databases, not {name}")
    return name


def _sqlite_path(url: str) -> Path:
    database = sqlite_file(url)
    if database is None:
        raise BackupError("DATABASE_URL names an in-memory SQLite database")
    return database


@contextmanager
def _atomic(target: Path) -> Iterator[Path]:
    """A temporary file next to ``target``, renamed over it if the block succeeds."""
    try:
        handle, name = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".tmp", dir=target.parent)
    except OSError as exc:
        raise BackupError(f"cannot write in {target.parent}: {exc.strerror}") from None
    os.close(handle)
    temp = Path(name)
    try:
        yield temp
        temp.chmod(0o600)  # pg_dump or SQLite may have recreated it with the umask's mode
        _fsync(temp, os.O_RDONLY)
        temp.replace(target)
        _fsync(target.parent, os.O_RDONLY | os.O_DIRECTORY)
    finally:
        temp.unlink(missing_ok=True)


def _fsync(path: Path, flags: int) -> None:
    handle = os.open(path, flags)
    try:
        os.fsync(handle)
    finally:
        os.close(handle)


def _connect(path: Path, mode: str) -> sqlite3.Connection:
    """A connection that never creates ``path`` (``mode`` is ``ro`` or ``rw``)."""
    return sqlite3.connect(
        f"{path.resolve().as_uri()}?mode={mode}", uri=True, timeout=BUSY_TIMEOUT_MS / 1000
    )


def _sqlite_copy(database: Path, temp: Path) -> None:
    try:
        with closing(_connect(database, "rw")) as source, closing(sqlite3.connect(temp)) as copy:
            source.backup(copy)
            # One self-contained file: no -wal beside it for the copy's readers to need.
            copy.execute("PRAGMA journal_mode=DELETE")
    except sqlite3.Error as exc:
        raise BackupError(f"cannot copy the database {database}: {exc}") from None


def _sqlite_restore(source: Path, database: Path) -> None:
    private_database(database)
    try:
        with (
            closing(_connect(source, "ro")) as backup_file,
            closing(sqlite3.connect(database, timeout=BUSY_TIMEOUT_MS / 1000)) as target,
        ):
            # One transaction on the target: a failure leaves it as it was.
            backup_file.backup(target)
    except sqlite3.Error as exc:
        raise BackupError(f"cannot write the database {database}: {exc}") from None


def _check_sqlite_backup(path: Path, label: str) -> int:
    """Check ``path`` is a sound SQLite copy of a migrated database; its number of studies."""
    if _magic(path) != "sqlite":
        raise BackupError(f"{label} is not a SQLite backup{_kind_hint(path)}")
    try:
        with closing(_connect(path, "ro")) as connection:
            problems = [row[0] for row in connection.execute("PRAGMA integrity_check")]
            if problems != ["ok"]:
                raise BackupError(f"{label} is damaged: {problems[0]}")
            tables = {row[0] for row in connection.execute("SELECT name FROM sqlite_master")}
            if "alembic_version" not in tables:
                raise BackupError(_UNMIGRATED.format(label))
            revisions = [row[0] for row in connection.execute(_REVISIONS)]
            studies = connection.execute("SELECT count(*) FROM studies").fetchone()
    except sqlite3.DatabaseError as exc:
        raise BackupError(f"{label} is not a readable SQLite backup: {exc}") from None
    for revision in revisions:
        if not is_known(revision):
            raise BackupError(
                f"{label} is at migration {revision}, which this version of demoshape does not "
                "know (a backup of a newer version?)"
            )
    return int(studies[0])


def _check_pg_archive(path: Path, label: str) -> None:
    """Check ``path`` is a pg_dump archive, readable by pg_restore, of a migrated database."""
    if _magic(path) != "pg_dump":
        raise BackupError(f"{label} is not a pg_dump archive{_kind_hint(path)}")
    listing = _run(["pg_restore", "--list", str(path)], dict(os.environ))
    if not _ALEMBIC_TABLE.search(listing):
        raise BackupError(_UNMIGRATED.format(label))


def _magic(path: Path) -> str | None:
    with path.open("rb") as handle:
        head = handle.read(len(_SQLITE_MAGIC))
    if head == _SQLITE_MAGIC:
        return "sqlite"
    return "pg_dump" if head.startswith(_PG_DUMP_MAGIC) else None


def _kind_hint(path: Path) -> str:
    kind = _magic(path)
    if kind == "sqlite":
        return " (it is a SQLite file: DATABASE_URL must name a SQLite database to restore it)"
    if kind == "pg_dump":
        return " (it is a pg_dump archive: DATABASE_URL must name a PostgreSQL database)"
    return ""


def _pg_tool(tool: str, url: str, *arguments: str) -> str:
    """Run ``pg_dump`` or ``pg_restore`` on the database at ``url``; returns its output."""
    parsed = make_url(url)
    plain = URL.create(
        "postgresql",
        username=parsed.username,
        host=parsed.host,
        port=parsed.port,
        database=parsed.database,
        query=parsed.query,
    )
    environment = dict(os.environ)
    if parsed.password is not None:
        environment["PGPASSWORD"] = str(parsed.password)
    dbname = f"--dbname={plain.render_as_string(hide_password=False)}"
    return _run([tool, dbname, *arguments], environment)


def _run(command: list[str], environment: dict[str, str]) -> str:
    """Run a PostgreSQL client tool; its stdout, or its last error line as a BackupError."""
    executable = shutil.which(command[0])
    if executable is None:
        raise BackupError(f"{command[0]} is not installed (PostgreSQL's client tools)")
    done = subprocess.run(
        [executable, *command[1:]], env=environment, capture_output=True, text=True, check=False
    )
    if done.returncode != 0:
        lines = done.stderr.strip().splitlines()
        raise BackupError(lines[-1] if lines else f"{command[0]} exited with {done.returncode}")
    return done.stdout
