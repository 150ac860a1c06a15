"""NAOqi 2.9's kind of connection: tcps with the robot's user and password.

The simulated robot serves tcp only (libqi's Python binding has no server certificate), so a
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
from robot.simulated import SimulatedRobot
from robot.tls_relay import TlsRelay, self_signed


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
