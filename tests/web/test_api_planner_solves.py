"""A real server killed (SIGKILL) while it solves a study's exact policy off the request path:
its start-up resumes the solve, on SQLite and on PostgreSQL served by 2 workers, whose parent's
start-up and both workers agree on the planner's state.

The test holds the policy file's lock (as a command solving the same file would), so the solve
cannot end before the kill, and releases it once the restarted server says ``solving``.
"""

from __future__ import annotations

import time
from pathlib import Path
from typing import Any

import pytest

from demoshape.client import ApiClient, connect
from demoshape.planning.files import file_lock
from demoshape.services import planners
from demoshape.study.protocol import Protocol
from support.api import TOKEN
from support.databases import fresh_database
from support.pinned import on, pinned
from support.server import Server
from support.two_features import solved_in_background_body

pytestmark = pytest.mark.slow

DEADLINE_S = 120.0


def _states(server: Server, study_id: int) -> list[str]:
    """The planner's state as each of the server's processes that serve says it."""
    if server.workers == 1:
        with connect(server.url, TOKEN) as api:
            return [api.study(study_id)["planner"]["state"]]
    states = []
    for index in range(server.workers):
        with pinned(server, index) as (api, port):
            states.append(on(port, api.raw.study(study_id)).json()["planner"]["state"])
    return states


def _wait_ready(server: Server, study_id: int) -> None:
    deadline = time.monotonic() + DEADLINE_S
    while _states(server, study_id) != ["ready"] * server.workers:
        assert time.monotonic() < deadline, "the restarted server never solved the policy"
        time.sleep(0.1)


def _in_active_block(api: ApiClient, study_id: int) -> int:
    enrolled = api.enrol(
        study_id,
        condition_order=["active", "natural"],
        task_order=["forward", "backward"],
        override_reason="the active block waits for its planner",
    )
    api.end_familiarisation(enrolled["id"])
    return int(enrolled["id"])


def _aimed(instruction: dict[str, Any]) -> dict[str, Any]:
    return {
        "landing_distance_m": instruction["robot_to_target_m"],
        "lateral_offset_m": instruction["robot_to_target_y_m"],
    }


@pytest.mark.parametrize("served", ["sqlite", "postgresql:2"])
def test_a_server_killed_while_solving_resumes_the_solve_at_start_up(
    served: str, tmp_path: Path, request: pytest.FixtureRequest
) -> None:
    backend, _, count = served.partition(":")
    body = solved_in_background_body()
    policy = planners.policy_path(tmp_path / "data", Protocol.model_validate(body))
    with fresh_database(backend, tmp_path, request) as url:
        server = Server(tmp_path, url, workers=int(count or 1))
        server.start()
        try:
            with file_lock(policy):
                with connect(server.url, TOKEN) as api:
                    created = api.raw.create_study(protocol=body)
                    assert created.status_code == 201, created.text
                    study_id = int(created.json()["id"])
                    pid = _in_active_block(api, study_id)
                    assert api.session(pid)["next"]["planner"]["state"] == "solving"
                assert _states(server, study_id) == ["solving"] * server.workers
                server.kill()
                assert not policy.exists()
                server.start()
                assert _states(server, study_id) == ["solving"] * server.workers
            _wait_ready(server, study_id)
            with connect(server.url, TOKEN) as api:
                instruction = api.session(pid)["next"]
                assert instruction["planner"] is None
                stored = api.raw.submit_demonstration(pid, _aimed(instruction))
                assert stored.status_code == 201, stored.text
                assert stored.json()["demonstration"]["decision"]["target_cell"] is not None
        finally:
            server.stop()
    assert "Traceback" not in (tmp_path / "server.log").read_text()
