"""Several stations at once, through a real uvicorn server on SQLite and on PostgreSQL.

Two experimenters acting on the same participant from the version of the session they were
shown (``If-Match``) can never both succeed; enrolments raced from many stations keep the
counterbalancing exact. On PostgreSQL the tests run against 2 worker processes as well.
"""

from __future__ import annotations

from collections import Counter
from contextlib import AbstractContextManager, ExitStack
from functools import partial
from typing import Any

import httpx
import pytest

from demoshape.client import ApiClient, connect
from support.api import TOKEN
from support.databases import BACKENDS
from support.server import Server, race
from support.shared_servers import BackendServers

ROUNDS = 8


@pytest.fixture(params=[*BACKENDS, "postgresql:2"])
def server(request: pytest.FixtureRequest, backend_servers: BackendServers) -> Server:
    """The test process's shared server of each backend (each test makes its own study)."""
    return backend_servers.on(str(request.param))


def _client(server: Server) -> AbstractContextManager[ApiClient]:
    return connect(server.url, TOKEN, timeout_s=30.0)


def _participant(api: ApiClient) -> int:
    study = api.raw.create_study("paper-ballthrow")
    assert study.status_code == 201, study.text
    enrolled = api.raw.enrol(study.json()["id"])
    assert enrolled.status_code == 201, enrolled.text
    return int(enrolled.json()["id"])


def _etag(api: ApiClient, pid: int) -> str:
    response = api.raw.session(pid)
    assert response.status_code == 200, response.text
    return response.headers["ETag"]


def _demonstrations(api: ApiClient, pid: int) -> list[dict[str, Any]]:
    response = api.raw.demonstrations(pid)
    assert response.status_code == 200, response.text
    return list(response.json())


def _one_won(responses: list[httpx.Response], success: int, state_refuses: bool = False) -> None:
    """One of ``responses`` succeeded; the other was refused as stale (412), or, when the
    winner left a state that refuses the loser's step anyway (``state_refuses``), possibly
    for that state (409: a precondition is ignored when the request would fail without it)."""
    refused = {412, 409} if state_refuses else {412}
    won = [r for r in responses if r.status_code == success]
    lost = [r for r in responses if r.status_code in refused]
    assert (len(won), len(lost)) == (1, 1), [r.text for r in responses]
    loser = lost[0]
    assert loser.headers["content-type"].startswith("application/problem+json")
    assert "If-Match" in loser.text or loser.status_code == 409


def test_two_stations_submitting_the_same_throw_never_both_succeed(server: Server) -> None:
    with _client(server) as api, _client(server) as first, _client(server) as second:
        pid = _participant(api)
        for round_ in range(ROUNDS):
            seen = _etag(api, pid)
            responses = race(
                [
                    partial(
                        client.raw.submit_demonstration,
                        pid,
                        {"landing_distance_m": 0.5 + 0.1 * k},
                        if_match=seen,
                        idempotency_key=f"r{round_}-{k}",
                    )
                    for k, client in enumerate((first, second))
                ]
            )
            _one_won(responses, 201)
            winner = next(r for r in responses if r.status_code == 201)
            assert winner.headers["ETag"] != seen
            assert winner.headers["ETag"] == _etag(api, pid)
        assert len(_demonstrations(api, pid)) == ROUNDS


def test_a_stale_station_cannot_void_or_pause(server: Server) -> None:
    with _client(server) as api, _client(server) as first, _client(server) as second:
        pid = _participant(api)
        stored = api.raw.submit_demonstration(pid, {"landing_distance_m": 1.0})
        assert stored.status_code == 201, stored.text
        demo = stored.json()["demonstration"]["id"]
        seen = _etag(api, pid)
        tape, wrong = {"landing_distance_m": 0.9}, {"landing_distance_m": 1.1}
        again = partial(
            first.raw.correct_demonstration, pid, demo, "tape slipped", tape, if_match=seen
        )
        misread = partial(
            second.raw.correct_demonstration, pid, demo, "misread", wrong, if_match=seen
        )
        # The loser finds the demonstration voided by the winner.
        _one_won(race([again, misread]), 201, state_refuses=True)
        assert sum(d["voided_at"] is None for d in _demonstrations(api, pid)) == 1

        seen = _etag(api, pid)
        pause = partial(first.raw.pause, pid, if_match=seen)
        withdraw = partial(second.raw.withdraw, pid, "asked to stop", if_match=seen)
        # A pause after the withdrawal is refused by the state (withdrawn), a withdrawal after
        # the pause by its precondition.
        _one_won(race([pause, withdraw]), 200, state_refuses=True)
        assert api.session(pid)["state"] in ("paused", "withdrawn")


def test_a_retry_of_a_stored_throw_is_replayed_not_refused(server: Server) -> None:
    """The idempotent replay comes first: a retry after a lost answer is not a stale write."""
    with _client(server) as api:
        pid = _participant(api)
        seen = _etag(api, pid)
        send = partial(
            api.raw.submit_demonstration,
            pid,
            {"landing_distance_m": 0.8},
            if_match=seen,
            idempotency_key="lost-answer",
        )
        first = send()
        again = send()
        assert (first.status_code, again.status_code) == (201, 201)
        assert again.headers["Idempotent-Replayed"] == "true"
        assert len(_demonstrations(api, pid)) == 1


def test_a_double_click_raced_from_two_connections_stores_once(server: Server) -> None:
    """The same entry sent twice at once (a retry racing the original) is stored once."""
    with _client(server) as api, _client(server) as first, _client(server) as second:
        pid = _participant(api)
        for round_ in range(ROUNDS):
            key = f"double-{round_}"
            body = {"landing_distance_m": 0.6 + 0.05 * round_}
            responses = race(
                [
                    partial(c.raw.submit_demonstration, pid, body, idempotency_key=key)
                    for c in (first, second)
                ]
            )
            assert [r.status_code for r in responses] == [201, 201], [r.text for r in responses]
            replayed = [r.headers.get("Idempotent-Replayed") for r in responses]
            assert replayed.count("true") == 1 and replayed.count(None) == 1, replayed
            ids = {r.json()["demonstration"]["id"] for r in responses}
            assert len(ids) == 1
        assert len(_demonstrations(api, pid)) == ROUNDS


def test_a_malformed_if_match_is_a_field_error(server: Server) -> None:
    with _client(server) as api:
        pid = _participant(api)
        response = api.raw.submit_demonstration(
            pid, {"landing_distance_m": 0.8}, if_match="yesterday"
        )
        assert response.status_code == 422, response.text
        assert "If-Match" in response.text
        assert _demonstrations(api, pid) == []


def test_twenty_enrolments_raced_from_many_stations_stay_balanced(server: Server) -> None:
    with _client(server) as api:
        study = api.raw.create_study("paper-ballthrow")
        assert study.status_code == 201, study.text
        study_id = study.json()["id"]
        with ExitStack() as stack:
            clients = [stack.enter_context(_client(server)) for _ in range(20)]
            responses = race([partial(c.raw.enrol, study_id) for c in clients])
        assert [r.status_code for r in responses] == [201] * 20, [r.text for r in responses]
        enrolled = [r.json() for r in responses]
        assert len({p["code"] for p in enrolled}) == 20
        cells = Counter((tuple(p["condition_order"]), tuple(p["task_order"])) for p in enrolled)
        # Two conditions and two tasks: AB/BA x AB/BA, 5 participants in each of the 4 cells.
        assert sorted(cells.values()) == [5, 5, 5, 5], cells
        listed = api.participants(study_id)
        assert len(listed) == 20
