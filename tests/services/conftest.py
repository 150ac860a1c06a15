"""Domain fixtures: a study context over a freshly migrated database and a settable clock."""

from __future__ import annotations

from collections.abc import Callable, Iterator
from pathlib import Path

import pytest

from demoshape.services.context import ServiceContext
from demoshape.store.database import Database
from support.clocks import Clock


@pytest.fixture
def clock() -> Clock:
    """The context's clock."""
    return Clock()


@pytest.fixture
def context(tmp_path: Path, database_url: str, clock: Clock) -> Iterator[ServiceContext]:
    """A context on a migrated database of each backend, with its files under ``tmp_path``."""
    database = Database(database_url)
    yield ServiceContext(database, tmp_path / "data", clock)
    database.dispose()


@pytest.fixture
def fresh(
    tmp_path: Path, database_url: str, clock: Clock
) -> Iterator[Callable[[], ServiceContext]]:
    """A new context on the same database each call: an empty cache, as in another process."""
    databases: list[Database] = []

    def make() -> ServiceContext:
        databases.append(Database(database_url))
        return ServiceContext(databases[-1], tmp_path / "data", clock)

    yield make
    for database in databases:
        database.dispose()
