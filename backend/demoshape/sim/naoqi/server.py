"""Serve the simulated Pepper on a local qi session until told to stop.

The session listens standalone (it is its own service directory, as a robot's NAOqi is), on
tcp only: libqi's Python binding cannot give a session a certificate, so it cannot serve
``tcps`` (the tests put a TLS relay in front of it to exercise the adapter's ``tcps`` path).
"""

from __future__ import annotations

import threading
from collections.abc import Callable
from urllib.parse import urlsplit

from demoshape.robot.qi_runtime import new_session
from demoshape.sim.naoqi.clock import SimClock
from demoshape.sim.naoqi.pepper import SimPepper
from demoshape.sim.naoqi.services import (
    ALMotion,
    ALRobotPosture,
    ALTextToSpeech,
    DemoshapeSimulation,
)


def _check_listen_url(listen: str) -> None:
    """Refuse what libqi would not listen on (it never answers for a port above 65535)."""
    url = urlsplit(listen)
    if url.scheme != "tcp":
        raise ValueError(
            "the simulated robot listens on tcp://HOST:PORT "
            "(libqi's Python binding cannot serve tcps)"
        )
    try:
        port = url.port
    except ValueError:
        port = None
    if not url.hostname or port is None or url.path not in ("", "/"):
        raise ValueError("the listen URL is tcp://HOST:PORT with a port from 0 to 65535")


def serve(
    listen: str,
    clock: SimClock,
    ready: Callable[[str], None],
    stop: threading.Event,
    start_pose: tuple[float, float, float] = (0.0, 0.0, 0.0),
    arm_stiffness: float = 1.0,
) -> None:
    """Listen on ``listen`` (``tcp://HOST:PORT``; port 0: any), call ``ready(url)``, serve
    the robot standing at ``start_pose``, its right arm at ``arm_stiffness``.

    Returns when ``stop`` is set, after closing the session.
    """
    _check_listen_url(listen)
    robot = SimPepper(clock, start_pose)
    robot.stiffness.update(dict.fromkeys(robot.stiffness, arm_stiffness))
    session = new_session()
    try:
        session.listenStandalone(listen)
    except RuntimeError as exc:
        raise ValueError(f"cannot listen on {listen}: {exc}") from None
    services = {
        "ALMotion": ALMotion(robot),
        "ALTextToSpeech": ALTextToSpeech(robot),
        "ALRobotPosture": ALRobotPosture(robot),
        "DemoshapeSimulation": DemoshapeSimulation(robot),
    }
    for name, service in services.items():
        session.registerService(name, service)
    try:
        ready(session.endpoints()[0])
        stop.wait()
    finally:
        session.close()
