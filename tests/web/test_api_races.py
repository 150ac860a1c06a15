"""Several stations at once, through a real uvicorn server on SQLite and on PostgreSQL.

Two experimenters acting on the same participant from the version of the session they were
shown (``If-Match``) can never both succeed; enrolments raced from many stations keep the
counterbalancing exact.
"""

from __future__ import annotations

import threading
from collections import Counter
from collections.abc import Callable, Iterator
from concurrent.futures import ThreadPoolExecutor
from functools import partial
from typing import Any

import httpx
import pytest

from databases import BACKENDS, fresh_database
from web.conftest import AUTH
from web.server import Server

ROUNDS = 8


@pytest.fixture(scope="module", params=BACKENDS)
def server(
    request: pytest.FixtureRequest, tmp_path_factory: pytest.TempPathFactory
) -> Iterator[Server]:
    """One server per backend for this module's tests (each makes its own study)."""
    root = tmp_path_factory.mktemp("races")
    with fresh_database(str(request.param), root, request) as url:
        running = Server(root, url)
        running.start()
        yield running
        running.stop()


def _race(calls: list[Callable[[], httpx.Response]]) -> list[httpx.Response]:
    """Run ``calls`` at once: every thread waits at a barrier, then sends."""
    barrier = threading.Barrier(len(calls))

    def run(call: Callable[[], httpx.Response]) -> httpx.Response:
        barrier.wait()
        return call()

    with ThreadPoolExecutor(len(calls)) as pool:
        return list(pool.map(run, calls))


def _client(server: Server) -> httpx.Client:
    return httpx.Client(base_url=server.url, headers=AUTH, timeout=30.0)


def _participant(api: httpx.Client) -> int:
    study = api.post("/api/studies", json={"preset": "paper-ballthrow"})
    assert study.status_code == 201, study.text
    enrolled = api.post(f"/api/studies/{study.json()['id']}/participants", json={})
    assert enrolled.status_code == 201, enrolled.text
    return int(enrolled.json()["id"])


def _etag(api: httpx.Client, pid: int) -> str:
    response = api.get(f"/api/participants/{pid}/session")
    assert response.status_code == 200, response.text
    return response.headers["ETag"]


def _demonstrations(api: httpx.Client, pid: int) -> list[dict[str, Any]]:
    response = api.get(f"/api/participants/{pid}/demonstrations")
    assert response.status_code == 200, response.text
    return list(response.json())


def _one_won(responses: list[httpx.Response], success: int) -> None:
    statuses = sorted(r.status_code for r in responses)
    assert statuses == sorted([success, 412]), [r.text for r in responses]
    loser = next(r for r in responses if r.status_code == 412)
    assert loser.headers["content-type"].startswith("application/problem+json")
    assert "If-Match" in loser.text


def _post(
    client: httpx.Client, path: str, body: dict[str, Any], headers: dict[str, str]
) -> Callable[[], httpx.Response]:
    return partial(client.post, path, json=body, headers=headers)


def test_two_stations_submitting_the_same_throw_never_both_succeed(server: Server) -> None:
    with _client(server) as api, _client(server) as first, _client(server) as second:
        pid = _participant(api)
        path = f"/api/participants/{pid}/demonstrations"
        for round_ in range(ROUNDS):
            seen = _etag(api, pid)
            responses = _race(
                [
                    _post(
                        client,
                        path,
                        {"landing_distance_m": 0.5 + 0.1 * k},
                        {"If-Match": seen, "Idempotency-Key": f"r{round_}-{k}"},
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
        path = f"/api/participants/{pid}"
        stored = api.post(f"{path}/demonstrations", json={"landing_distance_m": 1.0})
        assert stored.status_code == 201, stored.text
        void = f"{path}/demonstrations/{stored.json()['demonstration']['id']}/correction"
        seen = {"If-Match": _etag(api, pid)}
        again = {"reason": "tape slipped", "re_enter": {"landing_distance_m": 0.9}}
        misread = {"reason": "misread", "re_enter": {"landing_distance_m": 1.1}}
        _one_won(_race([_post(first, void, again, seen), _post(second, void, misread, seen)]), 201)
        assert sum(d["voided_at"] is None for d in _demonstrations(api, pid)) == 1

        seen = {"If-Match": _etag(api, pid)}
        pause = _post(first, f"{path}/pause", {}, seen)
        withdraw = _post(second, f"{path}/withdraw", {"reason": "asked to stop"}, seen)
        _one_won(_race([pause, withdraw]), 200)
        assert api.get(f"{path}/session").json()["state"] in ("paused", "withdrawn")


def test_a_retry_of_a_stored_throw_is_replayed_not_refused(server: Server) -> None:
    """The idempotent replay comes first: a retry after a lost answer is not a stale write."""
    with _client(server) as api:
        pid = _participant(api)
        seen = _etag(api, pid)
        headers = {"If-Match": seen, "Idempotency-Key": "lost-answer"}
        path = f"/api/participants/{pid}/demonstrations"
        first = api.post(path, json={"landing_distance_m": 0.8}, headers=headers)
        again = api.post(path, json={"landing_distance_m": 0.8}, headers=headers)
        assert (first.status_code, again.status_code) == (201, 201)
        assert again.headers["Idempotent-Replayed"] == "true"
        assert len(_demonstrations(api, pid)) == 1


def test_a_double_click_raced_from_two_connections_stores_once(server: Server) -> None:
    """The same entry sent twice at once (a retry racing the original) is stored once."""
    with _client(server) as api, _client(server) as first, _client(server) as second:
        pid = _participant(api)
        path = f"/api/participants/{pid}/demonstrations"
        for round_ in range(ROUNDS):
            headers = {"Idempotency-Key": f"double-{round_}"}
            body = {"landing_distance_m": 0.6 + 0.05 * round_}
            responses = _race([_post(c, path, body, headers) for c in (first, second)])
            assert [r.status_code for r in responses] == [201, 201], [r.text for r in responses]
            replayed = [r.headers.get("Idempotent-Replayed") for r in responses]
            assert replayed.count("true") == 1 and replayed.count(None) == 1, replayed
            ids = {r.json()["demonstration"]["id"] for r in responses}
            assert len(ids) == 1
        assert len(_demonstrations(api, pid)) == ROUNDS


def test_a_malformed_if_match_is_a_field_error(server: Server) -> None:
    with _client(server) as api:
        pid = _participant(api)
        response = api.post(
            f"/api/participants/{pid}/demonstrations",
            json={"landing_distance_m": 0.8},
            headers={"If-Match": "yesterday"},
        )
        assert response.status_code == 422, response.text
        assert "If-Match" in response.text
        assert _demonstrations(api, pid) == []


def test_twenty_enrolments_raced_from_many_stations_stay_balanced(server: Server) -> None:
    with _client(server) as api:
        study = api.post("/api/studies", json={"preset": "paper-ballthrow"})
        assert study.status_code == 201, study.text
        path = f"/api/studies/{study.json()['id']}/participants"
        clients = [_client(server) for _ in range(20)]
        try:
            responses = _race([lambda c=c: c.post(path, json={}) for c in clients])
        finally:
            for c in clients:
                c.close()
        assert [r.status_code for r in responses] == [201] * 20, [r.text for r in responses]
        enrolled = [r.json() for r in responses]
        assert len({p["code"] for p in enrolled}) == 20
        cells = Counter((tuple(p["condition_order"]), tuple(p["task_order"])) for p in enrolled)
        # Two conditions and two tasks: AB/BA x AB/BA, 5 participants in each of the 4 cells.
        assert sorted(cells.values()) == [5, 5, 5, 5], cells
        listed = api.get(path).json()
        assert len(listed) == 20
