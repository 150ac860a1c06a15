"""Fixtures shared by the test folders: the databases of the storage, study and API tests, and
Playwright (one per test process: a second ``sync_playwright`` in the same process fails).
"""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path

import pytest
from playwright.sync_api import Playwright, sync_playwright

from demoshape.store.migrate import upgrade
from support.databases import BACKENDS, fresh_database
from support.postgres import PostgresServer, PostgresUnavailableError, postgres_server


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


@pytest.fixture
def database_url(empty_database_url: str) -> str:
    """A fresh database migrated to the newest revision by the real migrations."""
    upgrade(empty_database_url)
    return empty_database_url


@pytest.fixture(scope="session")
def playwright() -> Iterator[Playwright]:
    """Playwright's sync API, shared by the browser tests of every folder."""
    with sync_playwright() as running:
        yield running
