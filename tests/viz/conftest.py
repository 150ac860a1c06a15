"""Viz fixtures: a study context on a fresh SQLite file and the 3D page on a free port."""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path

import pytest

from demoshape.services.context import ServiceContext
from demoshape.store.database import Database
from demoshape.store.migrate import upgrade
from demoshape.viz.live import VizHandle, start_viz
from viz.steps import SECRET


@pytest.fixture
def context(tmp_path: Path) -> Iterator[ServiceContext]:
    """A study context over a freshly migrated database."""
    url = f"sqlite:///{tmp_path / 'demoshape.db'}"
    upgrade(url)
    database = Database(url)
    yield ServiceContext(database, tmp_path / "data")
    database.dispose()


@pytest.fixture
def viz(context: ServiceContext) -> Iterator[VizHandle]:
    """The 3D page on a free port, stopped after the test."""
    handle = start_viz(context, SECRET)
    yield handle
    handle.stop()
