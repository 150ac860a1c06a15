"""The databases the storage, study and API tests run on: a SQLite file, a PostgreSQL database.

A test (or fixture of any scope) asks for :data:`BACKENDS` as a parameter and gets an empty
database with :func:`fresh_database`, or one at the newest migration with
:func:`migrated_database`; the ``empty_database_url`` and ``database_url`` fixtures in
``tests/conftest.py`` do it per test, with ids ``[sqlite]`` and ``[postgresql]``. A migrated
database is a copy of one the real migrations brought to the newest revision once per test
process (a SQLite file, a PostgreSQL template database): the same schema, without running the
migrations for every test (their own tests run them, from nothing and on old data).
"""

from __future__ import annotations

import shutil
import sqlite3
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

import pytest

from demoshape.store.migrate import upgrade
from support.postgres import PostgresServer

BACKENDS = ("sqlite", "postgresql")


@contextmanager
def fresh_database(backend: str, root: Path, request: pytest.FixtureRequest) -> Iterator[str]:
    """An empty database's URL on ``backend``, removed afterwards.

    SQLite's is ``root/demoshape.db``; PostgreSQL's is a new database on the session's server
    (the ``postgres_server`` fixture, started on first use).
    """
    if backend == "sqlite":
        yield f"sqlite:///{root / 'demoshape.db'}"
        return
    if backend != "postgresql":
        raise ValueError(f"unknown database backend {backend!r}")
    server: PostgresServer = request.getfixturevalue("postgres_server")
    with server.database() as url:
        yield url


@contextmanager
def migrated_database(
    backend: str, root: Path, request: pytest.FixtureRequest, sqlite_template: Path
) -> Iterator[str]:
    """A database's URL on ``backend`` at the newest migration, removed afterwards.

    SQLite's is ``root/demoshape.db``, a copy of ``sqlite_template`` (a file the migrations
    brought to the newest revision); PostgreSQL's a copy of the session's server's template.
    """
    if backend == "sqlite":
        target = root / "demoshape.db"
        shutil.copy2(sqlite_template, target)
        yield f"sqlite:///{target}"
        return
    if backend != "postgresql":
        raise ValueError(f"unknown database backend {backend!r}")
    server: PostgresServer = request.getfixturevalue("postgres_server")
    with server.migrated_database() as url:
        yield url


def migrated_sqlite_file(folder: Path) -> Path:
    """A SQLite file in ``folder`` that the real migrations brought to the newest revision,
    whole in its one file (no write-ahead log beside it), ready to be copied."""
    path = folder / "demoshape.db"
    upgrade(f"sqlite:///{path}")
    sqlite3.connect(path).close()  # the last connection checkpoints and removes the WAL
    leftovers = [p.name for p in folder.iterdir() if p != path]
    assert not leftovers, f"the migrated SQLite file is not whole: {leftovers}"
    return path
