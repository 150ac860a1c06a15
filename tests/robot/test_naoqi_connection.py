"""Connecting, losing and regaining the robot; credentials kept out of sight."""

from __future__ import annotations

import socket
import subprocess
import sys
import threading

import pytest

from demoshape.robot.access import robot_from_settings
from demoshape.robot.adapter import Backoff, RobotState, RobotUnavailableError
from demoshape.robot.naoqi import NaoqiRobot
from demoshape.robot.qi_runtime import Credentials
from demoshape.settings import Settings
from robot.attempts import disconnected_while_connecting, silent_peer
from support.simulated_robot import SimulatedRobot, move_under_way, wait_for

QUICK = Backoff(first_s=0.05, factor=2.0, max_s=0.2)


def closed_port_url() -> str:
    """A loopback URL nothing listens on (a robot that is switched off)."""
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        return f"tcp://127.0.0.1:{probe.getsockname()[1]}"


def test_an_unreachable_robot_is_unavailable() -> None:
    adapter = NaoqiRobot(closed_port_url(), call_timeout_s=2)
    with pytest.raises(RobotUnavailableError, match="cannot reach"):
        adapter.connect()
    assert adapter.state == RobotState.UNAVAILABLE
    with pytest.raises(RobotUnavailableError):
        adapter.move_base(0.1)


def test_disconnecting_ends_an_attempt_to_reach_a_robot_that_does_not_answer() -> None:
    with silent_peer() as port:  # accepts the connection, never speaks qi
        adapter = NaoqiRobot(f"tcp://127.0.0.1:{port}", call_timeout_s=60)
        # Within 2 s, not the 60 s the attempt would otherwise have waited.
        assert disconnected_while_connecting(adapter)
        assert adapter.state == RobotState.DISCONNECTED


@pytest.mark.parametrize("url", ["http://pepper:9559", "pepper:9559", ""])
def test_a_url_that_is_not_qi_is_refused(url: str) -> None:
    with pytest.raises(ValueError, match="tcp://"):
        NaoqiRobot(url)


def test_a_lost_robot_shows_within_two_seconds_and_reconnects_in_the_same_frame(
    fresh_robot: SimulatedRobot,
) -> None:
    adapter = NaoqiRobot(fresh_robot.url)
    adapter.connect()
    fresh_robot.run_while_advancing(lambda: adapter.move_base(0.2))
    fresh_robot.kill()

    assert wait_for(lambda: adapter.state == RobotState.UNAVAILABLE, timeout_s=2.0) < 2.0
    with pytest.raises(RobotUnavailableError):
        adapter.base_position()
    told_to_stop = threading.Event()
    told_to_stop.set()
    assert not adapter.reconnect(told_to_stop, QUICK)  # nothing answers: it gives up when told

    again = SimulatedRobot(listen=fresh_robot.url)
    try:
        assert adapter.reconnect(threading.Event(), QUICK)
        assert adapter.state == RobotState.CONNECTED
        # The restarted robot stands at its odometry's origin, where the adapter's frame
        # began: the frame was kept, not fixed again.
        here = adapter.base_position()
        assert (here.x, here.y) == pytest.approx((0.0, 0.0), abs=1e-6)
    finally:
        adapter.disconnect()
        again.close()


def test_a_robot_lost_during_a_move_fails_the_move(fresh_robot: SimulatedRobot) -> None:
    adapter = NaoqiRobot(fresh_robot.url)
    adapter.connect()
    worker, failure = move_under_way(
        lambda: adapter.move_base(0.3), fresh_robot, RobotUnavailableError
    )
    fresh_robot.kill()
    worker.join(5)
    assert failure and adapter.state == RobotState.UNAVAILABLE


def test_credentials_are_never_shown() -> None:
    settings = Settings(
        robot_url="tcps://pepper.local:9503", robot_user="nao", robot_password="s3cret-pw"
    )
    adapter = robot_from_settings(settings)
    assert adapter is not None and adapter.url == "tcps://pepper.local:9503"
    for text in (repr(settings), str(settings), repr(adapter), repr(Credentials("nao", "pw-2"))):
        assert "s3cret-pw" not in text and "pw-2" not in text
    assert robot_from_settings(Settings(robot_url="")) is None
    assert adapter._credentials == Credentials("nao", "s3cret-pw")  # the settings' account
    chosen = robot_from_settings(settings, "tcps://other.local:9503")
    assert chosen is not None and chosen.url == "tcps://other.local:9503"
    assert chosen._credentials is None  # bound to DEMOSHAPE_ROBOT_URL, not to any address


def test_qi_prints_nothing_on_stdout() -> None:
    """libqi warns on stdout at its first session; the adapter's commands print JSON there."""
    code = (
        "from demoshape.robot.naoqi import NaoqiRobot\n"
        "from demoshape.robot.adapter import RobotUnavailableError\n"
        f"robot = NaoqiRobot({closed_port_url()!r}, call_timeout_s=2)\n"
        "try:\n    robot.connect()\nexcept RobotUnavailableError:\n    pass\n"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert done.stdout == ""
