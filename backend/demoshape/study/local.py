"""The study service on the configured database, for commands run next to the server."""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager

from demoshape.settings import Settings
from demoshape.store.database import Database
from demoshape.store.migrate import upgrade
from demoshape.study.service import StudyService


@contextmanager
def open_service(settings: Settings | None = None) -> Iterator[StudyService]:
    """A service on ``DATABASE_URL`` and the data directory, migrating the database first."""
    settings = settings or Settings()
    upgrade(settings.database_url)
    database = Database(settings.database_url, settings.sqlite_synchronous)
    try:
        yield StudyService(database, settings.data_dir)
    finally:
        database.dispose()
