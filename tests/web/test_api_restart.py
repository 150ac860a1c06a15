"""SIGKILL a real server mid-session; after a restart on the same database nothing is lost."""

from __future__ import annotations

import random
from collections.abc import Iterator
from pathlib import Path

import httpx
import pytest

from web.conftest import AUTH
from web.server import Server
from web.walk import submit, throw_for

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
    with httpx.Client(base_url=server.url, headers=AUTH, timeout=10) as client:
        study = client.post("/api/studies", json={"preset": "paper-ballthrow"}).json()
        pid = client.post(
            f"/api/studies/{study['id']}/participants",
            json={
                "condition_order": ["active", "natural"],
                "task_order": ["forward", "backward"],
                "override_reason": "restart test starts with the planner",
            },
        ).json()["id"]
        client.post(f"/api/participants/{pid}/familiarisation/end", json={})
        accepted: list[int] = []
        last: dict[str, object] = {}
        for k in range(9):
            instruction = client.get(f"/api/participants/{pid}/session").json()["next"]
            last = submit(client, pid, throw_for(instruction, rng), f"throw-{k}")
            accepted.append(int(last["demonstration"]["id"]))  # type: ignore[index]

    server.kill()
    server.start()

    with httpx.Client(base_url=server.url, headers=AUTH, timeout=10) as client:
        stored = client.get(f"/api/participants/{pid}/demonstrations").json()
        assert [d["id"] for d in stored] == accepted
        session = client.get(f"/api/participants/{pid}/session").json()
        assert session["state"] == "block"
        assert session["next"] == last["next"]
        assert session["next"]["planner_name"] == "exact"
        retry = client.post(
            f"/api/participants/{pid}/demonstrations",
            json={"landing_distance_m": last["demonstration"]["landing_distance_m"]},  # type: ignore[index]
            headers={"Idempotency-Key": "throw-8"},
        )
        assert retry.status_code == 201
        assert retry.headers["Idempotent-Replayed"] == "true"
        assert len(client.get(f"/api/participants/{pid}/demonstrations").json()) == len(accepted)
