"""The databases the storage, study and API tests run on: a SQLite file, a PostgreSQL database.

A test (or fixture of any scope) asks for :data:`BACKENDS` as a parameter and gets an empty
database with :func:`fresh_database`; the ``database_url`` and ``empty_database_url`` fixtures
in ``tests/conftest.py`` do it per test, with ids ``[sqlite]`` and ``[postgresql]``.
"""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

import pytest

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
