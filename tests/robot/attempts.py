"""An attempt to connect the adapter that a disconnect ends.

A peer that accepts and never speaks, and the attempt run on a thread of its own.
"""

from __future__ import annotations

import socket
import threading
from collections.abc import Iterator
from contextlib import contextmanager

from demoshape.robot.adapter import RobotState, RobotUnavailableError
from demoshape.robot.naoqi import NaoqiRobot
from support.simulated_robot import wait_for

ENDED_WITHIN_S = 2.0
"""How long a disconnect may take to end the attempt (not the call timeout it would wait)."""


@contextmanager
def silent_peer() -> Iterator[int]:
    """A loopback port that accepts connections and never speaks (neither qi nor TLS)."""
    with socket.socket() as silent:
        silent.bind(("127.0.0.1", 0))
        silent.listen()
        yield int(silent.getsockname()[1])


def disconnected_while_connecting(adapter: NaoqiRobot) -> list[RobotUnavailableError]:
    """Connect ``adapter`` on a thread of its own and disconnect it once it is connecting: the
    errors the attempt ended with, which it must have done within :data:`ENDED_WITHIN_S`."""
    failure: list[RobotUnavailableError] = []

    def connect() -> None:
        try:
            adapter.connect()
        except RobotUnavailableError as exc:
            failure.append(exc)

    attempt = threading.Thread(target=connect, daemon=True)
    attempt.start()
    wait_for(lambda: adapter.state == RobotState.CONNECTING)
    adapter.disconnect()
    attempt.join(ENDED_WITHIN_S)
    assert not attempt.is_alive(), f"the attempt still runs {ENDED_WITHIN_S} s after disconnect"
    return failure
