"""A study server's robot in tests: a real server with the simulated Pepper, and waiting on
what a session shows."""

from __future__ import annotations

import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import numpy as np

from demoshape.client import ApiClient
from support.server import Server
from support.simulated_robot import SimulatedRobot, wait_for

Body = dict[str, Any]
TEACH_S = 1.0


@contextmanager
def robot_server(
    root: Path, attached: bool = True, listen: str = "tcp://127.0.0.1:0"
) -> Iterator[tuple[Server, SimulatedRobot]]:
    """A real server (files under ``root``) and the simulated Pepper (its own process,
    stepped clock, listening on ``listen``), attached through ``DEMOSHAPE_ROBOT_URL`` unless
    not ``attached`` (then the API or the dashboard attaches it); both stopped afterwards."""
    simulated = SimulatedRobot(listen=listen)
    try:
        server = Server(root, env={"DEMOSHAPE_ROBOT_URL": simulated.url} if attached else {})
        try:
            server.start()
            yield server, simulated
        finally:
            server.stop()
    finally:
        simulated.close()


def enrol_active_first(api: ApiClient, study_id: int) -> int:
    """A participant whose first block is active (the robot moves between throws), in it."""
    response = api.raw.enrol(
        study_id,
        condition_order=["active", "natural"],
        task_order=["forward", "backward"],
        override_reason="the robot's moves are under test",
    )
    assert response.status_code == 201, response.text
    pid = int(response.json()["id"])
    assert api.raw.end_familiarisation(pid).status_code == 200
    return pid


def enrol_in_a_new_study(api: ApiClient) -> int:
    """A participant of a new study of the paper's protocol, in its active first block."""
    return enrol_active_first(api, int(api.create_study("paper-ballthrow")["id"]))


def at_instruction(api: ApiClient, robot: SimulatedRobot) -> tuple[int, Body]:
    """A participant of a new study in its active first block once the robot stands at the
    block's first instruction: the participant and the session that shows it there."""
    pid = enrol_in_a_new_study(api)
    return pid, session_when(lambda: api.session(pid), arrived_at_instruction, robot)


def submit_throw(api: ApiClient, pid: int, key: str, **extra: Any) -> Body:
    """The answer to a throw landing at 1 m (with ``extra`` fields) under ``key``; 201 or
    AssertionError."""
    response = api.raw.submit_demonstration(
        pid, {"landing_distance_m": 1.0, **extra}, idempotency_key=key
    )
    assert response.status_code == 201, response.text
    body: Body = response.json()
    return body


def session_when(
    read: Callable[[], Body],
    holds: Callable[[Body], bool],
    robot: SimulatedRobot | None = None,
    timeout_s: float = 30.0,
) -> Body:
    """The first session ``read`` returns for which ``holds``, advancing the simulated
    robot's stepped clock between reads; AssertionError with the last one after
    ``timeout_s``."""
    deadline = time.monotonic() + timeout_s
    while True:
        body = read()
        if holds(body):
            return body
        if time.monotonic() > deadline:
            raise AssertionError(f"not within {timeout_s} s: {body.get('robot')}")
        if robot is not None and robot.process.poll() is None:
            robot.test.advance(0.1)
        time.sleep(0.01)


def robot_state(state: str) -> Callable[[Body], bool]:
    """Whether a session's robot is in ``state``."""
    return lambda body: body["robot"] is not None and body["robot"]["state"] == state


def arrived_at_instruction(body: Body) -> bool:
    """Whether a session's robot stands at its instruction's position (within 1 cm)."""
    robot = body["robot"]
    return (
        robot is not None
        and robot["state"] == "arrived"
        and abs(robot["base_position_m"] - body["next"]["base_position_m"]) <= 0.01
    )


def teacher() -> list[list[float]]:
    """A (30, 6) joint trajectory within the joint limits: the shoulder swings forward."""
    q = np.tile(np.array([-1.2, -0.3, 1.2, 0.9, 0.1, 0.6]), (30, 1))
    q[:, 0] = np.linspace(-1.2, 0.4, 30)
    q[:, 3] = np.linspace(0.9, 0.2, 30)
    rows: list[list[float]] = q.tolist()
    return rows


def teach(simulated: SimulatedRobot) -> None:
    """The teacher moves the compliant arm through :func:`teacher`, and the recording has
    sampled the arm after it ended."""
    simulated.test.teach(teacher(), TEACH_S)
    simulated.test.advance(TEACH_S + 0.5)
    after = simulated.test.angle_reads()
    wait_for(lambda: simulated.test.angle_reads() >= after + 2)
