"""SIGKILL a real server mid-session; after a restart on the same database nothing is lost."""

from __future__ import annotations

import random
from collections.abc import Iterator
from pathlib import Path

import pytest

from demoshape.client import connect
from support.api import TOKEN
from support.server import Server
from support.walk import submit, throw_for

pytestmark = pytest.mark.slow


@pytest.fixture
def server(tmp_path: Path, empty_database_url: str) -> Iterator[Server]:
    """A server on each backend, always stopped at the end."""
    running = Server(tmp_path, empty_database_url)
    running.start()
    yield running
    running.stop()


def test_a_killed_server_resumes_exactly(server: Server) -> None:
    rng = random.Random(3)
    with connect(server.url, TOKEN, timeout_s=10) as api:
        study = api.create_study("paper-ballthrow")
        pid = api.enrol(
            study["id"],
            condition_order=["active", "natural"],
            task_order=["forward", "backward"],
            override_reason="restart test starts with the planner",
        )["id"]
        api.end_familiarisation(pid)
        accepted: list[int] = []
        last: dict[str, object] = {}
        for k in range(9):
            instruction = api.session(pid)["next"]
            last = submit(api, pid, throw_for(instruction, rng), f"throw-{k}")
            accepted.append(int(last["demonstration"]["id"]))  # type: ignore[index]

    server.kill()
    server.start()

    with connect(server.url, TOKEN, timeout_s=10) as api:
        stored = api.demonstrations(pid)
        assert [d["id"] for d in stored] == accepted
        session = api.session(pid)
        assert session["state"] == "block"
        assert session["next"] == last["next"]
        assert session["next"]["planner_name"] == "exact"
        retry = api.raw.submit_demonstration(
            pid,
            {"landing_distance_m": last["demonstration"]["landing_distance_m"]},  # type: ignore[index]
            idempotency_key="throw-8",
        )
        assert retry.status_code == 201
        assert retry.headers["Idempotent-Replayed"] == "true"
        assert len(api.demonstrations(pid)) == len(accepted)
