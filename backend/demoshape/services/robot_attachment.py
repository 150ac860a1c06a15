"""Attaching the station's robot: at start-up from ``DEMOSHAPE_ROBOT_URL``, or by address
from the dashboard's session page.

One process holds a robot's connection: the server's (its routes and the station's threads
live there). Attaching replaces the robot attached before, which is released first (its move
stopped, a recording under way ended with the arm's stiffness restored, the connection
closed), so two stations never drive one robot; attaching and detaching are serialised, and
the price of releasing before connecting is that the station has no robot for the moment a
replacement takes. Only the address comes through the API: a ``tcps`` robot's user and
password are the settings' (``DEMOSHAPE_ROBOT_USER``, ``DEMOSHAPE_ROBOT_PASSWORD``), so an
address carrying either is refused, and the refusal does not repeat it.
"""

from __future__ import annotations

import re
import threading
from dataclasses import dataclass
from urllib.parse import urlsplit

from demoshape.robot.naoqi import robot_from_settings
from demoshape.services.context import ServiceContext
from demoshape.services.robot_station import RobotStation
from demoshape.settings import Settings
from demoshape.study.errors import InvalidInputError

_HOST = re.compile(r"[A-Za-z0-9](?:[A-Za-z0-9.-]{0,251}[A-Za-z0-9])?|\[[0-9A-Fa-f:.]+\]")
_SCHEMES = (
    "a robot's address is tcp://HOST:PORT (NAOqi 2.5, port 9559) "
    "or tcps://HOST:PORT (NAOqi 2.9, port 9503)"
)
_attaching = threading.Lock()


@dataclass(frozen=True)
class AttachedRobot:
    """The station's robot: its address and the adapter's state (both None: none attached)."""

    url: str | None
    state: str | None


def checked_url(url: str) -> str:
    """``url`` as ``SCHEME://HOST:PORT`` when it is a robot's address (``tcp`` or ``tcps``, a
    host, a port from 1 to 65535, nothing else); :class:`InvalidInputError` on ``url`` if not."""
    try:
        parts = urlsplit(url.strip())
    except ValueError:  # an unclosed [ of an IPv6 address, say
        raise InvalidInputError("url", _SCHEMES) from None
    if parts.scheme not in ("tcp", "tcps"):
        raise InvalidInputError("url", _SCHEMES)
    if "@" in parts.netloc:
        raise InvalidInputError(
            "url",
            "a robot's address carries no user or password: a tcps robot's account is the "
            "server's DEMOSHAPE_ROBOT_USER and DEMOSHAPE_ROBOT_PASSWORD",
        )
    try:
        port = parts.port
    except ValueError:
        port = None
    host = parts.netloc.rsplit(":", 1)[0]
    if port is None or not 0 < port < 65536 or not _HOST.fullmatch(host):
        raise InvalidInputError("url", f"{_SCHEMES}, with a host and a port from 1 to 65535")
    if parts.path not in ("", "/") or parts.query or parts.fragment:
        raise InvalidInputError("url", f"{_SCHEMES}, with nothing after the port")
    return f"{parts.scheme}://{host}:{port}"


def attached(context: ServiceContext) -> AttachedRobot:
    """The robot attached to the station now, without calling it."""
    station = context.robot
    if station is None:
        return AttachedRobot(None, None)
    return AttachedRobot(station.robot.url, station.robot.state.value)


def attach_from_settings(context: ServiceContext, settings: Settings) -> None:
    """Attach ``DEMOSHAPE_ROBOT_URL``'s robot, if it is set (the server's start-up)."""
    if settings.robot_url:
        attach(context, settings, settings.robot_url)


def attach(context: ServiceContext, settings: Settings, url: str) -> AttachedRobot:
    """Release the attached robot, if any, and attach the one at ``url`` (checked by
    :func:`checked_url`), with the settings' credentials; its thread connects on its own time,
    so a robot that does not answer shows as unavailable and the call returns at once."""
    address = checked_url(url)
    robot = robot_from_settings(settings, address)
    assert robot is not None
    with _attaching:
        _release(context)
        station = RobotStation(robot)
        context.robot = station
        station.start()
    return attached(context)


def detach(context: ServiceContext) -> AttachedRobot:
    """Release the attached robot, if any: its motion stopped, a recording ended with the
    arm's stiffness restored, its connection closed."""
    with _attaching:
        _release(context)
    return attached(context)


def _release(context: ServiceContext) -> None:
    station, context.robot = context.robot, None
    if station is not None:
        station.stop()
