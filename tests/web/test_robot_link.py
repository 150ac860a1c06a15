"""The link between a worker and its parent's robot desk (:mod:`demoshape.services.robot_link`):
the real socket, key and pickling in one process, each side on threads of its own.

A desk here is the real :class:`LocalDesk` without a robot (the answers of no robot attached),
or one that waits until released, to see a worker give up on a parent that does not answer.
"""

from __future__ import annotations

import threading
from collections.abc import Iterator
from multiprocessing.connection import Client
from pathlib import Path

import pytest

from demoshape.services.robot_desk import AttachedRobot, Attendance, LocalDesk
from demoshape.services.robot_link import DeskHost, LinkAddress, RemoteDesk, ReplyBounds
from demoshape.services.robot_orders import RobotStatus, Spot
from demoshape.study.errors import StateConflictError, StationUnreachableError

SESSION = Attendance(7, 3, None, True, Spot(1.5), False)


class WaitingDesk(LocalDesk):
    """A desk whose ``attend`` waits until ``release`` is set, then answers a status."""

    def __init__(self) -> None:
        super().__init__(None)
        self.release = threading.Event()

    def attend(self, session: Attendance) -> RobotStatus | None:
        self.release.wait(timeout=30)
        return RobotStatus("connected", session.origin.x)


@pytest.fixture
def host() -> Iterator[DeskHost]:
    serving = DeskHost(LocalDesk(None))
    serving.start()
    yield serving
    serving.stop()


def test_a_worker_gets_the_parents_answers_of_no_robot(host: DeskHost) -> None:
    desk = RemoteDesk(host.address)
    assert desk.attached() == AttachedRobot(None, None)
    assert desk.attend(SESSION) is None
    assert desk.arrived_at(7, Spot(0.2)) is False
    assert desk.held(7, 3) is None
    desk.finish_recording(7)
    with pytest.raises(StateConflictError, match="no robot is attached"):
        desk.order("start", 7, 3)
    with pytest.raises(StateConflictError, match="attaches no robot"):
        desk.attach("tcp://127.0.0.1:9559")
    desk.close()


def test_concurrent_calls_each_get_their_own_answer(host: DeskHost) -> None:
    desk = RemoteDesk(host.address)
    barrier = threading.Barrier(8)
    answers: dict[int, object] = {}

    def ask(index: int) -> None:
        barrier.wait()
        for _ in range(20):
            assert desk.arrived_at(index, Spot(0.1 * index)) is False
        answers[index] = desk.attached()

    threads = [threading.Thread(target=ask, args=(i,)) for i in range(8)]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join(timeout=30)
    assert answers == {i: AttachedRobot(None, None) for i in range(8)}
    desk.close()


def test_a_peer_without_the_key_is_refused_and_the_others_still_served(host: DeskHost) -> None:
    stranger = RemoteDesk(LinkAddress(host.address.path, b"not the key"))
    with pytest.raises(StationUnreachableError, match="cannot be reached"):
        stranger.attached()
    assert RemoteDesk(host.address).attached() == AttachedRobot(None, None)


def test_only_the_desks_calls_are_made(host: DeskHost) -> None:
    with Client(host.address.path, "AF_UNIX", host.address.authkey) as connection:
        connection.send(("close", ()))
        kind, detail = connection.recv()
        assert kind == "failed" and "no call 'close'" in detail
        connection.send(("attached", ()))
        assert connection.recv() == ("ok", AttachedRobot(None, None))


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
        assert desk.attend(SESSION) == RobotStatus("connected", 1.5)
    finally:
        waiting.release.set()
        host.stop()


def test_a_stopped_parent_is_unreachable_and_leaves_no_socket() -> None:
    host = DeskHost(LocalDesk(None))
    host.start()
    desk = RemoteDesk(host.address)
    assert desk.attached() == AttachedRobot(None, None)
    host.stop()
    assert not Path(host.address.path).parent.exists()
    with pytest.raises(StationUnreachableError):
        desk.attached()  # the pooled connection's parent is gone
    with pytest.raises(StationUnreachableError, match="cannot be reached"):
        desk.attached()
