"""The link between a worker and its parent's robot desk (:mod:`demoshape.station.link`):
the real socket, key and pickling in one process, each side on threads of its own.

A desk here is the real :class:`LocalDesk` without a robot (the answers of no robot attached),
or one that waits until released, to see a worker give up on a parent that does not answer.
"""

from __future__ import annotations

import ctypes
import multiprocessing
import socket
import threading
import time
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import replace
from multiprocessing.connection import Client
from pathlib import Path

import numpy as np
import pytest

from demoshape.robot.adapter import Trajectory
from demoshape.robot.naoqi import NaoqiRobot
from demoshape.station.desk import AttachedRobot, Attendance, LocalDesk, RecordingOrder
from demoshape.station.link import (
    HANDSHAKE_S,
    DeskHost,
    LinkAddress,
    RemoteDesk,
    ReplyBounds,
)
from demoshape.station.orders import Held, RobotStatus, Spot
from demoshape.study.errors import StateConflictError, StationUnreachableError

SESSION = Attendance(7, 3, None, True, Spot(1.5), False)
NOBODY = "tcp://127.0.0.1:1"
"""An address where no robot answers: a station attached to it keeps trying to connect."""


class StandInDesk(LocalDesk):
    """A desk that says a robot is attached and answers from its arguments alone, so that
    what crosses the link in each direction can be checked."""

    def __init__(self) -> None:
        super().__init__(None)

    @property
    def in_use(self) -> bool:
        return True

    def attached(self) -> AttachedRobot:
        return AttachedRobot("tcp://stand-in:9559", "connected")

    def attend(self, session: Attendance) -> RobotStatus | None:
        return RobotStatus("arrived", session.origin.x + session.participant_id)

    def arrived_at(self, participant_id: int, spot: Spot) -> bool:
        return participant_id == 7 and spot.x > 0

    def order(self, kind: RecordingOrder, participant_id: int, version: int) -> None:
        if kind == "stop":
            raise StateConflictError(f"no recording of {participant_id} at {version}")

    def held(self, participant_id: int, version: int) -> Held | None:
        trajectory = Trajectory(np.full((30, 6), participant_id), np.full((30, 6), version))
        return Held(participant_id, version, trajectory)


class WaitingDesk(StandInDesk):
    """A stand-in whose ``attend`` waits until ``release`` is set."""

    def __init__(self) -> None:
        super().__init__()
        self.release = threading.Event()

    def attend(self, session: Attendance) -> RobotStatus | None:
        self.release.wait(timeout=30)
        return super().attend(session)


@contextmanager
def hosting(desk: LocalDesk) -> Iterator[DeskHost]:
    """``desk`` served by a host, stopped afterwards."""
    host = DeskHost(desk)
    host.start()
    try:
        yield host
    finally:
        host.stop()


@pytest.fixture
def host() -> Iterator[DeskHost]:
    with hosting(StandInDesk()) as serving:
        yield serving


def test_a_worker_gets_its_parents_answers(host: DeskHost) -> None:
    desk = RemoteDesk(host.address)
    assert desk.might_record
    assert desk.attached() == AttachedRobot("tcp://stand-in:9559", "connected")
    assert desk.attend(SESSION) == RobotStatus("arrived", 8.5)
    assert desk.arrived_at(7, Spot(0.2)) is True
    assert desk.arrived_at(7, Spot(-0.2)) is False
    held = desk.held(7, 3)
    assert held is not None and held.trajectory is not None
    assert held.trajectory.joints[0, 0] == 7 and held.trajectory.hand[29, 5] == 3
    desk.order("start", 7, 3)
    with pytest.raises(StateConflictError, match="no recording of 7 at 3"):
        desk.order("stop", 7, 3)
    desk.close()


def test_without_a_robot_a_worker_asks_its_parent_nothing() -> None:
    parent = LocalDesk(None)
    with hosting(parent) as host:
        desk = RemoteDesk(host.address)
        assert not desk.might_record
        assert desk.run == parent.run != LocalDesk(None).run  # one run, the parent's
        with pytest.raises(StateConflictError, match="attaches no robot"):
            desk.attach(NOBODY)  # attaching always asks
    # The parent is gone, and the answers of no robot still come, from the worker itself.
    assert desk.attached() == AttachedRobot(None, None)
    assert desk.attend(SESSION) is None
    assert desk.arrived_at(7, Spot(0.2)) is False
    assert desk.held(7, 3) is None
    desk.finish_recording(7)
    with pytest.raises(StateConflictError, match="no robot is attached"):
        desk.order("start", 7, 3)
    with pytest.raises(StationUnreachableError):
        desk.detach()


def test_the_workers_flag_follows_an_attach_and_a_detach() -> None:
    parent = LocalDesk(lambda url: NaoqiRobot(url))
    with hosting(parent) as host:
        desk = RemoteDesk(host.address)
        assert not desk.might_record
        attached = desk.attach(NOBODY)
        assert attached.url == NOBODY and attached.state in ("connecting", "unavailable")
        assert desk.might_record
        assert desk.attend(SESSION) == RobotStatus("unavailable", None)
        assert desk.detach() == AttachedRobot(None, None)
        assert not desk.might_record
    parent.close()


def test_concurrent_calls_each_get_their_own_answer(host: DeskHost) -> None:
    desk = RemoteDesk(host.address)
    barrier = threading.Barrier(8)
    answers: dict[int, object] = {}

    def ask(index: int) -> None:
        barrier.wait()
        for _ in range(20):
            assert desk.arrived_at(7, Spot(index - 3.5)) is (index > 3)
        answers[index] = desk.attend(Attendance(index, 1, None, True, Spot(0.5), False))

    threads = [threading.Thread(target=ask, args=(i,)) for i in range(8)]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join(timeout=30)
    assert answers == {i: RobotStatus("arrived", i + 0.5) for i in range(8)}
    desk.close()


def test_a_peer_without_the_key_is_refused_and_the_others_still_served(host: DeskHost) -> None:
    stranger = RemoteDesk(replace(host.address, authkey=b"not the key"))
    with pytest.raises(StationUnreachableError, match="cannot be reached"):
        stranger.attached()
    assert RemoteDesk(host.address).attached().url == "tcp://stand-in:9559"


def test_only_the_desks_calls_are_made(host: DeskHost) -> None:
    with Client(host.address.path, "AF_UNIX", host.address.authkey) as connection:
        connection.send(("close", ()))
        kind, detail = connection.recv()
        assert kind == "failed" and "no call 'close'" in detail
        connection.send(("attached", ()))
        assert connection.recv() == ("ok", AttachedRobot("tcp://stand-in:9559", "connected"))


def test_a_parent_that_does_not_answer_in_time_is_503_material() -> None:
    waiting = WaitingDesk()
    host = DeskHost(waiting)
    host.start()
    try:
        desk = RemoteDesk(host.address, ReplyBounds(call_s=0.2))
        with pytest.raises(StationUnreachableError, match=r"did not answer within 0\.2 s"):
            desk.attend(SESSION)
        waiting.release.set()
        # The late answer went to the connection given up on: the next call has its own.
        assert desk.attend(SESSION) == RobotStatus("arrived", 8.5)
    finally:
        waiting.release.set()
        host.stop()


def test_a_stopped_parent_is_unreachable_and_leaves_no_socket() -> None:
    host = DeskHost(StandInDesk())
    host.start()
    desk = RemoteDesk(host.address)
    assert desk.attached().url == "tcp://stand-in:9559"
    host.stop()
    assert not Path(host.address.path).parent.exists()
    with pytest.raises(StationUnreachableError):
        desk.attached()  # the pooled connection's parent is gone
    with pytest.raises(StationUnreachableError, match="cannot be reached"):
        desk.attached()


def test_a_host_stops_at_once_wherever_its_accepting_thread_stands() -> None:
    def cycles() -> None:
        for _ in range(300):
            with hosting(StandInDesk()) as host:
                desk = RemoteDesk(host.address)
                desk.attached()  # stopped at once after, its thread maybe still starting
            desk.close()

    worker = threading.Thread(target=cycles, daemon=True)
    worker.start()
    worker.join(timeout=60)
    assert not worker.is_alive(), "a host's stop hung"


def _silent_peer(path: str) -> socket.socket:
    """A process of the server's user that connects to the desk's socket and never answers."""
    peer = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
    peer.connect(path)
    return peer


def test_a_peer_that_connects_and_never_answers_holds_up_no_attach_and_is_dropped() -> None:
    parent = LocalDesk(lambda url: NaoqiRobot(url))
    with hosting(parent) as host, _silent_peer(host.address.path) as silent:
        connected = time.monotonic()
        answers: list[AttachedRobot] = []
        attaching = threading.Thread(
            target=lambda: answers.append(RemoteDesk(host.address).attach(NOBODY)), daemon=True
        )
        attaching.start()
        attaching.join(timeout=10)
        assert answers and answers[0].url == NOBODY, "the attach waited on the silent peer"
        silent.settimeout(10)
        while silent.recv(4096):  # the challenge, never answered, then the end
            pass
        assert time.monotonic() - connected < HANDSHAKE_S + 3  # dropped at the bound
        assert RemoteDesk(host.address).detach() == AttachedRobot(None, None)
    parent.close()


def test_a_parent_that_never_completes_the_handshake_is_503_material(tmp_path: Path) -> None:
    with socket.socket(socket.AF_UNIX, socket.SOCK_STREAM) as parent:  # accepts, never speaks
        parent.bind(str(tmp_path / "desk"))
        parent.listen()
        flag = multiprocessing.get_context("spawn").RawValue(ctypes.c_bool, True)
        address = LinkAddress(str(tmp_path / "desk"), b"k" * 32, flag, "0" * 32)
        desk = RemoteDesk(address, ReplyBounds(handshake_s=0.5))
        failures: list[StationUnreachableError] = []

        def attach() -> None:
            try:
                desk.attach(NOBODY)
            except StationUnreachableError as exc:
                failures.append(exc)

        attaching = threading.Thread(target=attach, daemon=True)
        attaching.start()
        attaching.join(timeout=10)
        assert failures and "handshake" in str(failures[0])
