"""Briefings and exclusions raced from several stations through a real uvicorn server, on
SQLite and on PostgreSQL: a briefing is recorded once, an exclusion decided once."""

from __future__ import annotations

from contextlib import AbstractContextManager
from functools import partial

import pytest

from demoshape.client import ApiClient, connect, paths
from support.api import TOKEN
from support.databases import BACKENDS
from support.server import Server, race
from support.shared_servers import BackendServers
from support.walk import walk

STATIONS = 4


@pytest.fixture(params=BACKENDS)
def server(request: pytest.FixtureRequest, backend_servers: BackendServers) -> Server:
    """The test process's shared server of each backend (each test makes its own study)."""
    return backend_servers.on(str(request.param))


def _client(server: Server) -> AbstractContextManager[ApiClient]:
    return connect(server.url, TOKEN, timeout_s=30.0)


def _participant(api: ApiClient) -> int:
    study_id = int(api.create_study("paper-ballthrow")["id"])
    return int(api.enrol(study_id)["id"])


def test_a_briefing_raced_from_several_stations_is_recorded_once(server: Server) -> None:
    with _client(server) as api:
        pid = _participant(api)
        steps = api.session(pid)["steps"]
        block = next(s["index"] for s in steps if s["condition"] == "active")
        version = api.session(pid)["version"]
        responses = race([partial(api.raw.record_briefing, pid, block)] * STATIONS)
        assert [r.status_code for r in responses] == [201] * STATIONS, [r.text for r in responses]
        assert len({r.json()["shown_at"] for r in responses}) == 1
        replayed = [r.headers.get("Idempotent-Replayed") for r in responses]
        assert replayed.count(None) == 1
        assert [b["step_index"] for b in api.briefings(pid)] == [block]
        assert api.session(pid)["version"] == version


def test_an_exclusion_raced_from_several_stations_is_decided_once(server: Server) -> None:
    with _client(server) as api:
        pid = _participant(api)
        walk(api, pid, 1, until="questionnaire")
        participant = api.participant(pid)
        token = paths.questionnaire_token(participant["questionnaire_url"])
        api.submit_questionnaire(token, dict.fromkeys(participant["questionnaire_order"], 2))
        calls = [partial(api.raw.exclude_answer, pid, f"station {k}") for k in range(STATIONS)]
        responses = race(calls)
        statuses = sorted(r.status_code for r in responses)
        assert statuses == [201] + [409] * (STATIONS - 1), [r.text for r in responses]
        assert len(api.exclusion(pid)["decisions"]) == 1
