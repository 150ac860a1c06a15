"""An erasure raced against a throw on the same participant, through a real server.

Whichever commits first, no throw is ever left stored for an erased participant: the throw
either lands before the erasure (and is deleted with the rest) or finds no participant (404).
"""

from __future__ import annotations

from functools import partial

import pytest
from sqlalchemy import func, select

from demoshape.client import connect
from demoshape.store.database import make_engine
from demoshape.store.models import Demonstration, Participant
from support.api import TOKEN
from support.databases import BACKENDS
from support.server import Server, race
from support.shared_servers import BackendServers

ROUNDS = 6


@pytest.fixture(params=BACKENDS)
def server(request: pytest.FixtureRequest, backend_servers: BackendServers) -> Server:
    """The test process's shared server of each backend (each test makes its own study)."""
    return backend_servers.on(str(request.param))


def _stored(server: Server, participant_id: int) -> tuple[int, int]:
    """Rows of the participant and of their demonstrations, read straight from the database."""
    engine = make_engine(server.database_url, for_writes=False)
    try:
        with engine.connect() as connection:
            own = select(func.count()).where(Participant.id == participant_id)
            throws = select(func.count()).where(Demonstration.participant_id == participant_id)
            return int(connection.scalar(own) or 0), int(connection.scalar(throws) or 0)
    finally:
        engine.dispose()


def test_a_throw_raced_against_an_erasure_is_never_left_behind(server: Server) -> None:
    with (
        connect(server.url, TOKEN, timeout_s=30.0) as api,
        connect(server.url, TOKEN, timeout_s=30.0) as eraser,
        connect(server.url, TOKEN, timeout_s=30.0) as station,
    ):
        study_id = api.create_study("paper-ballthrow")["id"]
        for _ in range(ROUNDS):
            pid = api.enrol(study_id)["id"]
            api.submit_demonstration(pid, {"landing_distance_m": 0.9})
            throw = {"landing_distance_m": 1.1}
            erased, thrown = race(
                [
                    partial(eraser.raw.erase, pid, "the participant asked"),
                    partial(station.raw.submit_demonstration, pid, throw, if_match=None),
                ]
            )
            assert erased.status_code == 200, erased.text
            assert thrown.status_code in (201, 404), thrown.text
            assert _stored(server, pid) == (0, 0)
            assert api.raw.session(pid).status_code == 404
