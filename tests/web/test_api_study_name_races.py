"""Study names raced through a real uvicorn server on SQLite and on PostgreSQL: creations at
once still get unique names, and of two claims of one name exactly one wins."""

from __future__ import annotations

from contextlib import ExitStack
from functools import partial

import pytest

from demoshape.client import ApiClient, connect
from support.api import TOKEN
from support.databases import BACKENDS
from support.server import Server, race
from support.shared_servers import BackendServers

AT_ONCE = 4


@pytest.fixture(params=BACKENDS)
def server(request: pytest.FixtureRequest, backend_servers: BackendServers) -> Server:
    """The test process's shared server of each backend (each test makes its own study)."""
    return backend_servers.on(str(request.param))


def _clients(stack: ExitStack, server: Server) -> list[ApiClient]:
    return [stack.enter_context(connect(server.url, TOKEN, timeout_s=60.0)) for _ in range(AT_ONCE)]


def test_creations_at_once_get_unique_default_names(server: Server) -> None:
    with ExitStack() as stack:
        clients = _clients(stack, server)
        responses = race([partial(c.raw.create_study, "paper-ballthrow") for c in clients])
        assert [r.status_code for r in responses] == [201] * AT_ONCE, [r.text for r in responses]
        names = [s["name"] for s in clients[0].studies(include_archived=True)]
    assert len(set(names)) == len(names) >= AT_ONCE


def test_one_of_several_claims_of_a_name_wins(server: Server) -> None:
    with ExitStack() as stack:
        clients = _clients(stack, server)
        ids = [int(c.create_study("paper-ballthrow")["id"]) for c in clients[:2]]
        calls = [
            partial(clients[0].raw.create_study, "paper-ballthrow", name="Raced"),
            partial(clients[1].raw.create_study, "paper-ballthrow", name="Raced"),
            partial(clients[2].raw.update_study, ids[0], name="Raced"),
            partial(clients[3].raw.update_study, ids[1], name="Raced"),
        ]
        statuses = sorted(r.status_code for r in race(calls))
        names = [s["name"] for s in clients[0].studies(include_archived=True)]
    assert statuses[0] in (200, 201) and statuses[1:] == [409] * 3
    assert names.count("Raced") == 1
