"""Nothing lost in silence: a throw stored without a trajectory while a recording for it was
under way and broke says why (``recording_lost``), over real qi with the simulated Pepper (a
separate ``demoshape robot simulate`` process) under a real uvicorn server. The robot detached
during a recording, and killed during one, each leave their trace; a recorded throw (its
recording kept across a detach before the throw) and a throw with no recording say null; the
traces are stored, so a restarted server reads them back and the JSON and CSV exports carry
them. A server restarted while a recording was under way, or after it was recorded and
before its throw, makes that throw say ``restarted``. A recording another session takes over,
or a trajectory recorded and not yet thrown that another session records over, leaves its
trace too (an app in the test's process suffices there), and its re-entry keeps it."""

from __future__ import annotations

import csv
import io
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import httpx
import pytest

from demoshape.client import ApiClient
from support.api import AUTH
from support.robot_station import (
    Body,
    arrived_at_instruction,
    at_instruction,
    enrol_in_a_new_study,
    robot_server,
    robot_state,
    session_when,
    submit_throw,
    teach,
)
from support.server import Server, free_port
from support.simulated_robot import SimulatedRobot, wait_for

SQLITE_ONLY = pytest.mark.parametrize("database_backend", ["sqlite"], indirect=True)
INVALID_M = 5.0
"""A plausible landing outside the valid area: the aim stays, so the robot stays where it is."""


@pytest.fixture
def lab(tmp_path: Path) -> Iterator[tuple[Server, SimulatedRobot]]:
    """A server with the simulated robot (on a port of its own, to restart it) attached."""
    with robot_server(tmp_path, listen=f"tcp://127.0.0.1:{free_port()}") as running:
        yield running


def _throw(api: ApiClient, pid: int, key: str) -> Body:
    """The demonstration a throw outside the valid area stores (the robot stays put)."""
    demonstration: Body = submit_throw(api, pid, key, landing_distance_m=INVALID_M)["demonstration"]
    return demonstration


def _reattached(api: ApiClient, simulated: SimulatedRobot, pid: int) -> None:
    """Attach ``simulated`` again and wait until it stands at ``pid``'s instruction."""
    api.attach_robot(simulated.url)
    session_when(lambda: api.session(pid), arrived_at_instruction, simulated)


def _recorded(api: ApiClient, simulated: SimulatedRobot, pid: int) -> None:
    """Record a taught throw for ``pid``'s session and stop: kept for its next throw."""
    api.recording(pid, True)
    teach(simulated)
    assert api.recording(pid, False)["recording"] == "recorded"


def _traces(demonstrations: list[Any]) -> list[tuple[bool, str | None]]:
    return [(d["has_trajectory"], d["recording_lost"]) for d in demonstrations]


def test_a_detached_or_lost_robot_leaves_its_trace_on_the_throw_and_a_restart_reads_it(
    lab: tuple[Server, SimulatedRobot],
) -> None:
    server, simulated = lab
    with httpx.Client(base_url=server.url, headers=AUTH, timeout=30) as http:
        api = ApiClient(http)
        pid, _ = at_instruction(api, simulated)
        assert _throw(api, pid, "no-recording")["recording_lost"] is None
        _recorded(api, simulated, pid)
        api.detach_robot()  # between the stop and the throw: the desk keeps the recording
        assert _traces([_throw(api, pid, "recorded")]) == [(True, None)]

        _reattached(api, simulated, pid)
        api.recording(pid, True)
        assert api.detach_robot()["url"] is None
        assert _traces([_throw(api, pid, "detached")]) == [(False, "detached")]

        _reattached(api, simulated, pid)
        api.recording(pid, True)
        simulated.kill()
        session_when(lambda: api.session(pid), robot_state("unavailable"))
        assert _traces([_throw(api, pid, "lost")]) == [(False, "connection")]
        assert _throw(api, pid, "after")["recording_lost"] is None  # the trace is that throw's
        study = api.participant(pid)["study_id"]

    server.stop()
    server.start()

    expected = [(False, None), (True, None), (False, "detached"), (False, "connection")]
    expected.append((False, None))
    with httpx.Client(base_url=server.url, headers=AUTH, timeout=30) as http:
        api = ApiClient(http)
        assert _traces(api.demonstrations(pid)) == expected
        exported = api.export(study)["participants"][0]["demonstrations"]
        assert [d["recording_lost"] for d in exported] == [lost for _, lost in expected]
        rows = list(csv.DictReader(io.StringIO(api.export(study, "csv"))))
        assert [r["recording_lost"] for r in rows] == [lost or "" for _, lost in expected]


def test_a_restart_before_the_throw_leaves_its_trace(lab: tuple[Server, SimulatedRobot]) -> None:
    server, simulated = lab
    with httpx.Client(base_url=server.url, headers=AUTH, timeout=30) as http:
        api = ApiClient(http)
        pid, _ = at_instruction(api, simulated)
        _recorded(api, simulated, pid)

    server.stop()
    server.start()  # attaches the simulated robot again, from its settings
    with httpx.Client(base_url=server.url, headers=AUTH, timeout=30) as http:
        api = ApiClient(http)
        assert _traces([_throw(api, pid, "recorded")]) == [(False, "restarted")]
        session_when(lambda: api.session(pid), arrived_at_instruction, simulated)
        assert api.recording(pid, True)["recording"] == "recording"

    server.stop()
    server.start()
    with httpx.Client(base_url=server.url, headers=AUTH, timeout=30) as http:
        api = ApiClient(http)
        assert _traces([_throw(api, pid, "under-way")]) == [(False, "restarted")]
        assert _throw(api, pid, "after")["recording_lost"] is None  # the trace is that throw's
        expected = [(False, "restarted"), (False, "restarted"), (False, None)]
        assert _traces(api.demonstrations(pid)) == expected


@SQLITE_ONLY
def test_a_trajectory_another_session_records_over_before_its_throw_leaves_its_trace(
    station: ApiClient, simulated: SimulatedRobot
) -> None:
    api = station
    first, _ = at_instruction(api, simulated)
    _recorded(api, simulated, first)

    second = enrol_in_a_new_study(api)  # another dashboard: the robot serves it from now on
    session_when(lambda: api.session(second), arrived_at_instruction, simulated)
    api.recording(second, True)

    assert api.session(first)["robot"]["recording"] == "lost"
    assert _traces([_throw(api, first, "recorded-over")]) == [(False, "taken_over")]
    assert api.session(first)["robot"]["recording"] == "none"  # the throw stored the trace


@SQLITE_ONLY
def test_a_recording_another_session_takes_over_leaves_its_trace(
    station: ApiClient, simulated: SimulatedRobot
) -> None:
    api = station
    first, _ = at_instruction(api, simulated)
    second = enrol_in_a_new_study(api)
    api.recording(first, True)

    api.session(second)  # another dashboard: the robot serves the second participant now
    wait_for(lambda: list(simulated.motion.getStiffnesses("RArm")) == [1.0] * 6)

    assert api.session(first)["robot"]["recording"] == "lost"
    stored = _throw(api, first, "taken-over")
    assert _traces([stored]) == [(False, "taken_over")]
    again = {"landing_distance_m": INVALID_M - 1.0}
    re_entry = api.correct_demonstration(first, stored["id"], "mistyped", again)
    assert _traces([re_entry["demonstration"]]) == [(False, "taken_over")]  # the same throw
