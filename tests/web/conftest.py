"""API fixtures: an app over a fresh database at the newest migration (SQLite and PostgreSQL).

The app starts on a copy of a database the real migrations brought there once per test process
(``database_url``), so its start-up finds nothing to migrate; the tests that start an app on an
empty database (``empty_database_url``) see its start-up migrate it.
"""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path

import pytest
from fastapi.testclient import TestClient

from demoshape.client import ApiClient
from demoshape.web.app import create_app
from support.api import AUTH, START_POSE, settings_for
from support.simulated_robot import SimulatedRobot


@pytest.fixture
def client(tmp_path: Path, database_url: str) -> Iterator[TestClient]:
    """A client of a fresh app on a fresh database of each backend."""
    app = create_app(settings_for(tmp_path, database_url))
    with TestClient(app, headers=AUTH) as test_client:
        yield test_client


@pytest.fixture
def api(client: TestClient) -> ApiClient:
    """The API's client over ``client``: the same app, authenticated the same way."""
    return ApiClient(client)


@pytest.fixture
def study_id(api: ApiClient) -> int:
    """A study of the paper's protocol."""
    response = api.raw.create_study("paper-ballthrow")
    assert response.status_code == 201, response.text
    return int(response.json()["id"])


@pytest.fixture
def simulated() -> Iterator[SimulatedRobot]:
    """A simulated Pepper of the test's own (the adapter's frame starts where it stands)."""
    robot = SimulatedRobot(start_pose=",".join(map(str, START_POSE)))
    yield robot
    robot.close()


@pytest.fixture
def station(tmp_path: Path, database_url: str, simulated: SimulatedRobot) -> Iterator[ApiClient]:
    """The API of an app whose station has the simulated robot attached."""
    settings = settings_for(tmp_path, database_url).model_copy(update={"robot_url": simulated.url})
    with TestClient(create_app(settings), headers=AUTH) as client:
        yield ApiClient(client)
