"""NAOqi 2.9's kind of connection: tcps with the robot's user and password.

With pins given, the certificate the relay shows is checked before qi connects. The simulated
robot serves tcp only (libqi's Python binding has no server certificate), so a
TLS relay with a self-signed certificate stands in for the robot's port 9503. libqi's Python
binding has no server-side authenticator either: the simulated robot accepts any password,
so what the test checks is that the adapter speaks TLS and sends the credentials through it.
"""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path

import pytest

from demoshape.robot.adapter import RobotState, RobotUnavailableError
from demoshape.robot.naoqi import NaoqiRobot
from demoshape.robot.qi_runtime import Credentials
from robot.attempts import disconnected_while_connecting, silent_peer
from support.qi_capture import certificate_sha256
from support.simulated_robot import SimulatedRobot
from support.tls_relay import TlsRelay, self_signed

ACCOUNT = Credentials("nao", "s3cret-pw")


@pytest.fixture
def relay(robot: SimulatedRobot, tmp_path: Path) -> Iterator[TlsRelay]:
    """TLS on a loopback port in front of the module's simulated robot."""
    port = int(robot.url.rsplit(":", 1)[1])
    running = TlsRelay(port, *self_signed(tmp_path))
    yield running
    running.close()


def test_tcps_with_the_robots_user_and_password(robot: SimulatedRobot, relay: TlsRelay) -> None:
    adapter = NaoqiRobot(f"tcps://127.0.0.1:{relay.port}", Credentials("nao", "s3cret-pw"))
    adapter.connect()
    try:
        assert adapter.state == RobotState.CONNECTED
        connected = len(relay.received)
        reached = robot.run_while_advancing(lambda: adapter.move_base(0.1))
        assert reached.distance_to(0.1, 0.0) <= 0.01
        # The calls went through the TLS connection, not to the robot's tcp endpoint.
        assert len(relay.received) > connected
    finally:
        adapter.disconnect()
    assert b"nao" in relay.received and b"s3cret-pw" in relay.received
    assert relay.handshake_failures == 0


def test_plain_tcp_to_a_tls_port_is_not_a_connection(relay: TlsRelay) -> None:
    adapter = NaoqiRobot(f"tcp://127.0.0.1:{relay.port}", call_timeout_s=2)
    with pytest.raises(RobotUnavailableError):
        adapter.connect()
    assert relay.handshake_failures >= 1


def test_a_pinned_certificate_lets_the_account_through(
    robot: SimulatedRobot, relay: TlsRelay, tmp_path: Path
) -> None:
    pin = certificate_sha256(tmp_path / "cert.pem")
    adapter = NaoqiRobot(f"tcps://127.0.0.1:{relay.port}", ACCOUNT, pins=frozenset({pin}))
    adapter.connect()
    try:
        assert adapter.state == RobotState.CONNECTED
    finally:
        adapter.disconnect()
    assert b"s3cret-pw" in relay.received


def test_another_certificate_than_the_pinned_is_refused_before_the_account_is_sent(
    relay: TlsRelay,
) -> None:
    pins = frozenset({bytes(32), bytes(range(32))})
    adapter = NaoqiRobot(f"tcps://127.0.0.1:{relay.port}", ACCOUNT, pins=pins)
    with pytest.raises(RobotUnavailableError, match=r"SHA-256 .* password was not sent"):
        adapter.connect()
    assert adapter.state == RobotState.UNAVAILABLE
    assert relay.received == b""  # the check's handshake carried nothing; qi never connected


def test_disconnecting_ends_a_certificate_check_on_a_peer_that_never_answers() -> None:
    with silent_peer() as port:  # accepts the connection, never speaks TLS
        url = f"tcps://127.0.0.1:{port}"
        adapter = NaoqiRobot(url, ACCOUNT, call_timeout_s=60, pins=frozenset({bytes(32)}))
        # Within a slice of the check, not its 60 s.
        assert disconnected_while_connecting(adapter)
