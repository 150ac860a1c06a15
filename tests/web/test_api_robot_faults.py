"""A robot lost mid-block: the simulated Pepper (``demoshape robot simulate``) is killed and
restarted under a real uvicorn server while throws are submitted throughout. Nothing is
refused, delayed or lost; the session shows the robot unavailable within 2 s, and once the
server has reconnected the robot is back at the current instruction."""

from __future__ import annotations

import threading
import time
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import httpx
import pytest

from demoshape.client import ApiClient, connect
from support.api import TOKEN
from support.robot_station import (
    arrived_at_instruction,
    at_instruction,
    robot_server,
    robot_state,
    session_when,
)
from support.server import free_port
from support.simulated_robot import SimulatedRobot

INVALID_M = 5.0
"""A plausible landing outside the valid area: the block never completes, the aim stays."""


@dataclass
class Submitter:
    """Submits throws on a thread of its own until stopped, keeping every answer."""

    api: ApiClient
    pid: int
    answers: list[tuple[float, float, httpx.Response]] = field(default_factory=list)
    stop: threading.Event = field(default_factory=threading.Event)

    def run(self) -> None:
        while not self.stop.wait(0.05):
            sent = time.monotonic()
            response = self.api.raw.submit_demonstration(
                self.pid,
                {"landing_distance_m": INVALID_M},
                idempotency_key=f"throw-{len(self.answers)}",
            )
            self.answers.append((sent, time.monotonic(), response))

    def wait_for_more(self, throws: int) -> None:
        """Wait until ``throws`` more answers have come (AssertionError after 30 s)."""
        target = len(self.answers) + throws
        session_when(lambda: {"n": len(self.answers)}, lambda b: b["n"] >= target)

    def stored_between(self, start: float, end: float) -> list[dict[str, Any]]:
        """The demonstrations sent and answered within [start, end]."""
        return [r.json()["demonstration"] for s, d, r in self.answers if start <= s and d <= end]


@pytest.fixture
def lab(tmp_path: Path) -> Iterator[tuple[ApiClient, SimulatedRobot]]:
    """The API of a server with the simulated robot (on a port of its own, to restart it)
    attached, and the robot."""
    with (
        robot_server(tmp_path, listen=f"tcp://127.0.0.1:{free_port()}") as (server, simulated),
        connect(server.url, TOKEN, timeout_s=30) as api,
    ):
        yield api, simulated


def test_a_robot_killed_mid_block_and_restarted_loses_nothing(
    lab: tuple[ApiClient, SimulatedRobot],
) -> None:
    api, simulated = lab
    pid, shown = at_instruction(api, simulated)
    goal = shown["next"]["base_position_m"]
    assert abs(goal) > 0.01  # a restarted robot stands at 0 m: it must move back
    submitter = Submitter(api, pid)
    thread = threading.Thread(target=submitter.run)
    thread.start()
    try:
        submitter.wait_for_more(3)
        killing = time.monotonic()  # a throw answered after this may see the robot gone
        simulated.kill()
        killed = time.monotonic()
        lost = session_when(
            lambda: api.session(pid), lambda b: b["robot"]["state"] == "unavailable"
        )
        noticed = time.monotonic()
        assert lost["robot"]["base_position_m"] is None
        submitter.wait_for_more(3)  # the robot is gone: throws go on
        by_hand = api.raw.submit_demonstration(
            pid, {"landing_distance_m": INVALID_M, "robot_moved_by": "manual"}
        )
        assert by_hand.status_code == 201, by_hand.text
        outage_end = time.monotonic()
        simulated = SimulatedRobot(listen=simulated.url)
        back = session_when(lambda: api.session(pid), arrived_at_instruction, simulated, 60)
        arrived = time.monotonic()
        submitter.wait_for_more(3)
    finally:
        submitter.stop.set()
        thread.join()
        simulated.close()
    assert noticed - killed <= 2.0, f"unavailable only after {noticed - killed:.2f} s"
    assert back["next"]["base_position_m"] == goal
    assert [r.status_code for _, _, r in submitter.answers] == [201] * len(submitter.answers)
    assert max(done - sent for sent, done, _ in submitter.answers) < 2.0
    stored = api.demonstrations(pid)
    assert len(stored) == len(submitter.answers) + 1  # nothing lost
    manual_id = by_hand.json()["demonstration"]["id"]
    assert [d["robot_moved_by"] for d in stored if d["id"] == manual_id] == ["manual"]
    during = submitter.stored_between(noticed, outage_end)
    assert during and {d["robot_moved_by"] for d in during} == {"unconfirmed"}
    before = submitter.stored_between(0.0, killing)
    assert before and {d["robot_moved_by"] for d in before} == {"robot"}
    after = submitter.stored_between(arrived, float("inf"))
    assert after and {d["robot_moved_by"] for d in after} == {"robot"}


def test_a_robot_killed_during_a_recording_leaves_the_throw_stored_and_saying_why(
    lab: tuple[ApiClient, SimulatedRobot],
) -> None:
    api, simulated = lab
    pid, _ = at_instruction(api, simulated)
    assert api.recording(pid, True)["recording"] == "recording"

    simulated.kill()

    lost = session_when(lambda: api.session(pid), robot_state("unavailable"))
    assert lost["robot"]["recording"] == "lost"
    sent = time.monotonic()
    answer = api.raw.submit_demonstration(pid, {"landing_distance_m": 1.0})
    assert answer.status_code == 201, answer.text
    assert time.monotonic() - sent < 2.0  # the broken recording does not hold the throw
    assert answer.json()["demonstration"]["has_trajectory"] is False
    assert answer.json()["robot"]["recording"] == "lost"  # the trace of why
    # The robot comes back with the arm as the recording left it, compliant (as after a
    # network loss; a rebooted Pepper comes back stiff): the server restores it.
    back = SimulatedRobot(listen=simulated.url, arm_stiffness=0.0)
    try:
        again = session_when(lambda: api.session(pid), arrived_at_instruction, back, 60)
        assert list(back.motion.getStiffnesses("RArm")) == [1.0] * 6
        assert again["robot"]["recording"] == "lost"  # until the next recording starts
        assert api.recording(pid, True)["recording"] == "recording"
        assert api.recording(pid, False)["recording"] == "recorded"
    finally:
        back.close()
    (stored,) = api.demonstrations(pid)
    assert stored["has_trajectory"] is False
