"""``serve --workers 2`` on PostgreSQL with the simulated Pepper (its own process, over qi):
the parent process alone holds the robot's connection, and each worker drives it.

Which process holds a connection to the robot is read from ``/proc`` (the TCP sockets each
process has open to the robot's port), and each request goes to one chosen worker
(:mod:`web.pinned`).
"""

from __future__ import annotations

import time
from collections.abc import Callable, Iterator
from pathlib import Path
from urllib.parse import urlsplit

import numpy as np
import pytest

from support.databases import fresh_database
from support.pinned import on, pinned
from support.robot_station import (
    arrived_at_instruction,
    enrol_active_first,
    enrol_in_a_new_study,
    robot_state,
    session_when,
    teach,
    teacher,
)
from support.server import Server
from support.simulated_robot import SimulatedRobot

DEADLINE_S = 60.0
_ESTABLISHED = "01"


def _socket_inodes(pid: int) -> set[str]:
    inodes = set()
    for fd in Path(f"/proc/{pid}/fd").iterdir():
        try:
            target = fd.readlink().name
        except OSError:
            continue  # closed meanwhile
        if target.startswith("socket:["):
            inodes.add(target[len("socket:[") : -1])
    return inodes


def connections_to(pid: int, port: int) -> int:
    """How many established TCP connections process ``pid`` has to ``port``."""
    inodes = _socket_inodes(pid)
    count = 0
    for table in ("tcp", "tcp6"):
        for row in Path(f"/proc/{pid}/net/{table}").read_text().splitlines()[1:]:
            fields = row.split()
            remote_port = int(fields[2].rsplit(":", 1)[1], 16)
            if remote_port == port and fields[3] == _ESTABLISHED and fields[9] in inodes:
                count += 1
    return count


def _wait_until(condition: Callable[[], bool], what: str) -> None:
    deadline = time.monotonic() + DEADLINE_S
    while not condition():
        assert time.monotonic() < deadline, what
        time.sleep(0.05)


@pytest.fixture(scope="module")
def station(
    request: pytest.FixtureRequest, tmp_path_factory: pytest.TempPathFactory
) -> Iterator[tuple[Server, SimulatedRobot]]:
    """A server of 2 workers on a fresh PostgreSQL database, with DEMOSHAPE_ROBOT_URL naming
    the simulated Pepper."""
    root = tmp_path_factory.mktemp("workers-robot")
    simulated = SimulatedRobot()
    try:
        with fresh_database("postgresql", root, request) as url:
            running = Server(root, url, workers=2, env={"DEMOSHAPE_ROBOT_URL": simulated.url})
            running.start()
            try:
                yield running, simulated
            finally:
                running.stop()
    finally:
        simulated.close()


def _robot_port(simulated: SimulatedRobot) -> int:
    port = urlsplit(simulated.url).port
    assert port is not None
    return port


def _parent(server: Server) -> int:
    assert server.process is not None
    return server.process.pid


def test_the_parent_alone_holds_the_robots_connection(
    station: tuple[Server, SimulatedRobot],
) -> None:
    server, simulated = station
    port = _robot_port(simulated)
    _wait_until(lambda: connections_to(_parent(server), port) >= 1, "the parent never connected")
    assert [connections_to(pid, port) for pid in server.worker_pids()] == [0, 0]
    for index in range(2):
        with pinned(server, index) as (api, at):
            shown = on(at, api.raw.station_robot()).json()
            assert shown["url"] == simulated.url
            assert shown["state"] == "connected"


def test_either_worker_moves_the_robot_and_a_recording_begun_in_one_is_stored_by_the_other(
    station: tuple[Server, SimulatedRobot],
) -> None:
    server, simulated = station
    with pinned(server, 0) as (first, at_first), pinned(server, 1) as (second, at_second):
        study = on(at_first, first.raw.create_study("paper-ballthrow")).json()["id"]
        pid = enrol_active_first(first, study)
        session_when(
            lambda: on(at_first, first.raw.session(pid)).json(), arrived_at_instruction, simulated
        )
        assert on(at_second, second.raw.session(pid)).json()["robot"]["state"] == "arrived"

        started = on(at_second, second.raw.recording(pid, True))
        assert started.status_code == 200, started.text
        assert list(simulated.motion.getStiffnesses("RArm")) == [0.0] * 6
        teach(simulated)
        thrown = on(at_first, first.raw.submit_demonstration(pid, {"landing_distance_m": 1.0}))

        assert thrown.status_code == 201, thrown.text
        assert thrown.json()["demonstration"]["has_trajectory"] is True
        assert list(simulated.motion.getStiffnesses("RArm")) == [1.0] * 6
        demos = on(at_second, second.raw.export(study)).json()["participants"][0]
        joints = demos["demonstrations"][0]["joints"]
        np.testing.assert_allclose(joints[-1], teacher()[-1], atol=1e-6)
        # The robot followed the throw's next instruction, seen through the other worker.
        session_when(
            lambda: on(at_second, second.raw.session(pid)).json(), arrived_at_instruction, simulated
        )


def test_one_worker_detaches_the_robot_and_the_other_attaches_it_again(
    station: tuple[Server, SimulatedRobot],
) -> None:
    server, simulated = station
    port = _robot_port(simulated)
    with pinned(server, 0) as (first, at_first), pinned(server, 1) as (second, at_second):
        recorder = enrol_in_a_new_study(first)
        session_when(
            lambda: on(at_first, first.raw.session(recorder)).json(),
            arrived_at_instruction,
            simulated,
        )
        assert on(at_first, first.raw.recording(recorder, True)).status_code == 200
        detached = on(at_first, first.raw.detach_robot())
        assert detached.status_code == 200, detached.text
        assert on(at_second, second.raw.station_robot()).json() == {"url": None, "state": None}
        _wait_until(lambda: connections_to(_parent(server), port) == 0, "still connected")
        # The recording the detach broke is the next throw's trace, whichever worker takes it.
        body = {"landing_distance_m": 1.0, "robot_moved_by": "manual"}
        thrown = on(at_second, second.raw.submit_demonstration(recorder, body))
        assert thrown.status_code == 201, thrown.text
        assert thrown.json()["demonstration"]["recording_lost"] == "detached"
        pid = enrol_in_a_new_study(second)
        assert on(at_second, second.raw.session(pid)).json()["robot"] is None
        refused = on(at_first, first.raw.recording(pid, True))
        assert refused.status_code == 409, refused.text

        attached = on(at_second, second.raw.attach_robot(simulated.url))
        assert attached.status_code == 200, attached.text
        session_when(
            lambda: on(at_first, first.raw.session(pid)).json(), robot_state("arrived"), simulated
        )
    assert connections_to(_parent(server), port) >= 1
    assert [connections_to(pid, port) for pid in server.worker_pids()] == [0, 0]
