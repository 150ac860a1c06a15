"""``serve --workers 2`` on PostgreSQL: what must hold across the worker processes.

Each request goes to one chosen worker (:mod:`web.pinned`). The last test SIGKILLs the
server's parent process and waits for every worker, and the 3D page's process, to go.
"""

from __future__ import annotations

import socket
import time
from collections.abc import Callable, Iterator
from contextlib import ExitStack
from functools import partial
from pathlib import Path

import pytest

from demoshape.planning.files import file_lock
from demoshape.services import planners
from demoshape.study.protocol import Protocol
from support.cli_runner import run
from support.databases import fresh_database
from support.pinned import on, pinned
from support.server import Server, race
from support.two_features import solved_in_background_body

PASSWORD = "correct horse battery"
DEADLINE_S = 60.0


@pytest.fixture(scope="module")
def server(
    request: pytest.FixtureRequest, tmp_path_factory: pytest.TempPathFactory
) -> Iterator[Server]:
    """A server of 2 workers on a fresh PostgreSQL database, with the 3D page on."""
    root = tmp_path_factory.mktemp("workers")
    with fresh_database("postgresql", root, request) as url:
        running = Server(root, url, viz_port=1, workers=2)
        running.start()
        assert len(running.worker_pids()) == 2
        yield running
        running.stop()


def _wait_until(condition: Callable[[], bool], what: str) -> None:
    deadline = time.monotonic() + DEADLINE_S
    while not condition():
        assert time.monotonic() < deadline, what
        time.sleep(0.05)


def test_a_write_in_one_worker_is_read_in_the_other(server: Server) -> None:
    with pinned(server, 0) as (first, at_first), pinned(server, 1) as (second, at_second):
        study = on(at_first, first.raw.create_study("paper-ballthrow"))
        enrolled = on(at_first, first.raw.enrol(study.json()["id"]))
        pid = enrolled.json()["id"]
        for api, port in ((first, at_first), (second, at_second)):  # each caches the session
            assert on(port, api.raw.demonstrations(pid)).json() == []
            before = on(port, api.raw.session(pid)).headers["ETag"]
        stored = on(at_second, second.raw.submit_demonstration(pid, {"landing_distance_m": 0.7}))
        assert stored.status_code == 201, stored.text
        seen = on(at_first, first.raw.session(pid))
        assert seen.headers["ETag"] == stored.headers["ETag"] != before
        listed = on(at_first, first.raw.demonstrations(pid)).json()
        assert [d["landing_distance_m"] for d in listed] == [0.7]


def test_the_same_key_sent_to_both_workers_is_one_throw(server: Server) -> None:
    with pinned(server, 0) as (first, at_first), pinned(server, 1) as (second, at_second):
        study = on(at_first, first.raw.create_study("paper-ballthrow"))
        pid = on(at_first, first.raw.enrol(study.json()["id"])).json()["id"]
        for round_ in range(4):
            body = {"landing_distance_m": 0.5 + 0.1 * round_}
            send = [
                partial(api.raw.submit_demonstration, pid, body, idempotency_key=f"k{round_}")
                for api in (first, second)
            ]
            responses = race(send)
            for port, response in zip((at_first, at_second), responses, strict=True):
                assert on(port, response).status_code == 201, response.text
            replayed = [r.headers.get("Idempotent-Replayed") for r in responses]
            assert sorted(replayed, key=str) == [None, "true"], replayed
        listed = on(at_second, second.raw.demonstrations(pid)).json()
        assert len(listed) == 4


def test_the_login_limit_counts_the_attempts_of_every_worker(server: Server) -> None:
    with pinned(server, 0, None) as (first, at_first), pinned(server, 1, None) as (second, at_2):
        for attempt in range(5):
            api, port = (first, at_first) if attempt % 2 else (second, at_2)
            wrong = on(port, api.raw.login("admin", f"wrong password {attempt}"))
            assert wrong.status_code == 401, wrong.text
        for api, port in ((first, at_first), (second, at_2)):
            refused = on(port, api.raw.login("admin", PASSWORD))
            assert refused.status_code == 429, refused.text
            assert 1 <= int(refused.headers["Retry-After"]) <= 30


def test_the_per_address_limit_counts_the_names_tried_at_every_worker(server: Server) -> None:
    # 30 names an address in 60 s: counted by each worker alone, 31 attempts alternating
    # between two workers (with the 5 of the test above) would never reach it.
    statuses = []
    with pinned(server, 0, None) as (first, at_first), pinned(server, 1, None) as (second, at_2):
        for attempt in range(31):
            api, port = (first, at_first) if attempt % 2 else (second, at_2)
            answer = on(port, api.raw.login(f"nobody-{attempt}", "wrong password"))
            statuses.append(answer.status_code)
            if answer.status_code == 429:
                break
        assert statuses[-1] == 429 and set(statuses[:-1]) == {401}, statuses
        for api, port in ((first, at_first), (second, at_2)):
            refused = on(port, api.raw.login("yet another name", PASSWORD))
            assert refused.status_code == 429, refused.text
            assert "from this address" in refused.json()["detail"]
            assert 1 <= int(refused.headers["Retry-After"]) <= 60


def test_a_token_revoked_or_expired_in_one_worker_is_refused_by_the_other(
    server: Server,
) -> None:
    with pinned(server, 0) as (first, at_first):
        issued = on(at_first, first.raw.create_token("two workers")).json()
        short = on(at_first, first.raw.create_token("short", expires_in_s=3)).json()
    with ExitStack() as stack:
        by_second, at_second = stack.enter_context(pinned(server, 1, issued["token"]))
        assert on(at_second, by_second.raw.tokens()).status_code == 200
        with pinned(server, 0, issued["token"]) as (by_first, at_first):
            assert on(at_first, by_first.raw.logout()).status_code == 204
        assert on(at_second, by_second.raw.tokens()).status_code == 401
        expiring, at_expiring = stack.enter_context(pinned(server, 1, short["token"]))
        _wait_until(
            lambda: on(at_expiring, expiring.raw.tokens()).status_code == 401,
            "the expired token is still accepted",
        )


def test_both_workers_agree_on_a_planner_solved_in_one_of_them(server: Server) -> None:
    body = solved_in_background_body(name="Solved in a worker")
    policy = planners.policy_path(server.root / "data", Protocol.model_validate(body))
    with pinned(server, 0) as (first, at_first), pinned(server, 1) as (second, at_second):
        with file_lock(policy):  # the solve cannot end while both workers are asked
            created = on(at_first, first.raw.create_study(protocol=body))
            assert created.status_code == 201, created.text
            study_id = created.json()["id"]
            assert on(at_second, second.raw.study(study_id)).json()["planner"]["state"] == (
                "solving"
            )
            pid = on(at_second, second.raw.enrol(study_id, **_ACTIVE_FIRST)).json()["id"]
            assert on(at_second, second.raw.end_familiarisation(pid)).status_code == 200
            throw = {"landing_distance_m": 0.9, "lateral_offset_m": 0.0}
            refused = on(at_second, second.raw.submit_demonstration(pid, throw))
            assert refused.status_code == 409, refused.text
            assert refused.json()["type"] == "tag:demoshape,2026:problem/planner-solving"
            assert refused.headers["Retry-After"] == "5"
        for api, port in ((first, at_first), (second, at_second)):
            _wait_until(
                lambda api=api, port=port: (
                    on(port, api.raw.study(study_id)).json()["planner"]["state"] == "ready"
                ),
                "a worker never saw the policy solved",
            )
        instruction = on(at_second, second.raw.session(pid)).json()["next"]
        aimed = {
            "landing_distance_m": instruction["robot_to_target_m"],
            "lateral_offset_m": instruction["robot_to_target_y_m"],
        }
        assert on(at_second, second.raw.submit_demonstration(pid, aimed)).status_code == 201


_ACTIVE_FIRST = {
    "condition_order": ["active", "natural"],
    "task_order": ["forward", "backward"],
    "override_reason": "the active block waits for its planner",
}


def test_every_worker_reaches_the_one_3d_page(server: Server) -> None:
    log = (server.root / "server.log").read_text()
    assert log.count("its process on http://") == 1, log
    for index in range(2):
        with pinned(server, index) as (api, port):
            page = on(port, api.http.get("/viz/", headers={"Accept": "text/html"}))
            assert page.status_code == 200, page.text
            assert page.headers["Content-Security-Policy"].startswith("default-src 'self'")


def _gone(pid: int) -> bool:
    """Whether process ``pid`` has exited (a zombie nobody reaped has)."""
    try:
        return Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0] == "Z"
    except (FileNotFoundError, ProcessLookupError):
        return True


def _listening(port: int) -> bool:
    with socket.socket() as probe:
        return probe.connect_ex(("127.0.0.1", port)) == 0


def test_the_workers_and_the_3d_page_die_with_a_killed_parent(server: Server) -> None:
    workers, viz_port = server.worker_pids(), server.viz_process_port()
    assert not any(_gone(pid) for pid in workers)
    server.kill()
    for pid in workers:
        _wait_until(lambda pid=pid: _gone(pid), f"worker {pid} outlived its parent")
    _wait_until(lambda: not _listening(viz_port), "the 3D page outlived the server")


def test_several_workers_need_postgresql(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("DATABASE_URL", f"sqlite:///{tmp_path / 'demoshape.db'}")
    code, _, stderr = run("serve", "--workers", "2")
    assert code == 2
    assert stderr.strip().splitlines() == [
        "error: --workers above 1 needs PostgreSQL: DATABASE_URL names a SQLite database"
    ]
    assert not (tmp_path / "demoshape.db").exists()


@pytest.mark.parametrize(
    ("variable", "value", "named"),
    [
        ("DEMOSHAPE_ROBOT_URL", "tcps://nao:s3cret-pw@pepper:9503", "DEMOSHAPE_ROBOT_URL"),
        (
            "DEMOSHAPE_ROBOT_ALLOWED",
            "tcps://pepper-1:9503, tcps://nao:s3cret@p:1",
            "DEMOSHAPE_ROBOT_ALLOWED (its address 2)",
        ),
    ],
    ids=["robot-url", "robot-allowed"],
)
def test_a_robot_setting_that_is_no_robots_address_is_refused_before_the_start(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, variable: str, value: str, named: str
) -> None:
    monkeypatch.setenv("DATABASE_URL", f"sqlite:///{tmp_path / 'demoshape.db'}")
    monkeypatch.setenv(variable, value)
    code, _, stderr = run("serve")
    assert code == 2
    assert len(stderr.strip().splitlines()) == 1
    assert named in stderr and "s3cret" not in stderr
    assert not (tmp_path / "demoshape.db").exists()


def test_fewer_than_one_worker_is_refused(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("DATABASE_URL", "postgresql+psycopg://nobody@127.0.0.1:1/none")
    code, _, stderr = run("serve", "--workers", "0")
    assert code == 2
    assert stderr.strip().splitlines() == ["error: --workers must be at least 1"]
