"""Fixtures shared by the test folders: databases, shared real servers and Playwright.

The databases of the storage, study and API tests, the real servers a test process shares
(``tests/support/shared_servers.py``), and Playwright (one per test process: a second
``sync_playwright`` in the same process fails).
"""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import ExitStack
from pathlib import Path

import pytest
from playwright.sync_api import Playwright, sync_playwright

from support.databases import BACKENDS, fresh_database, migrated_database, migrated_sqlite_file
from support.postgres import PostgresServer, PostgresUnavailableError, postgres_server
from support.shared_servers import BackendServers, SharedServers


@pytest.fixture(scope="session", name="postgres_server")
def postgres_server_fixture() -> Iterator[PostgresServer]:
    """The PostgreSQL server of this test process (see ``tests/support/postgres.py``).

    A server that cannot be reached or started fails the tests that need it; it never skips.
    """
    try:
        with postgres_server() as server:
            yield server
    except PostgresUnavailableError as exc:
        pytest.fail(f"PostgreSQL is unavailable: {exc}", pytrace=False)


@pytest.fixture(params=BACKENDS)
def database_backend(request: pytest.FixtureRequest) -> str:
    """``sqlite`` or ``postgresql``: each test asking for a database runs on both."""
    return str(request.param)


@pytest.fixture
def empty_database_url(
    database_backend: str, tmp_path: Path, request: pytest.FixtureRequest
) -> Iterator[str]:
    """A fresh database with no tables (the app's start-up migrates it), removed afterwards."""
    with fresh_database(database_backend, tmp_path, request) as url:
        yield url


@pytest.fixture(scope="session")
def migrated_sqlite_template(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A SQLite file the real migrations brought to the newest revision, once per test process."""
    return migrated_sqlite_file(tmp_path_factory.mktemp("migrated-template"))


@pytest.fixture
def database_url(
    database_backend: str,
    tmp_path: Path,
    request: pytest.FixtureRequest,
    migrated_sqlite_template: Path,
) -> Iterator[str]:
    """A fresh database at the newest revision of the real migrations (a copy of one they
    brought there once per test process), removed afterwards."""
    with migrated_database(database_backend, tmp_path, request, migrated_sqlite_template) as url:
        yield url


@pytest.fixture(scope="session")
def playwright() -> Iterator[Playwright]:
    """Playwright's sync API, shared by the browser tests of every folder."""
    with sync_playwright() as running:
        yield running


@pytest.fixture(scope="session")
def shared_servers(tmp_path_factory: pytest.TempPathFactory) -> Iterator[SharedServers]:
    """The plain server (SQLite, the 3D page off) and the 3D page's, shared by this test process."""
    with ExitStack() as stack:
        yield SharedServers(stack, tmp_path_factory)


@pytest.fixture(scope="session")
def backend_servers(
    tmp_path_factory: pytest.TempPathFactory,
    shared_servers: SharedServers,
    postgres_server: PostgresServer,
) -> Iterator[BackendServers]:
    """A server per database backend (``postgresql:2``: 2 workers), shared by this test process."""
    with ExitStack() as stack:
        yield BackendServers(stack, tmp_path_factory, shared_servers, postgres_server)
