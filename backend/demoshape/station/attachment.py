"""Attaching the station's robot: from ``DEMOSHAPE_ROBOT_URL`` or the session page.

Attaching the station's robot: at start-up from ``DEMOSHAPE_ROBOT_URL``, or by address
from the dashboard's session page.

The desk of the process that holds the robot does the attaching
(:class:`~demoshape.station.desk.LocalDesk`); here is what comes before it: the
address, checked. Only the address comes through the API: a ``tcps`` robot's user and
password are the settings' (``DEMOSHAPE_ROBOT_USER``, ``DEMOSHAPE_ROBOT_PASSWORD``) of the
process that holds the robot, so an address carrying either is refused, and the refusal does
not repeat it. Those settings go only to the addresses the lab configured
(:mod:`demoshape.robot.access`): with ``DEMOSHAPE_ROBOT_ALLOWED`` set, an address outside it
is refused here; without it, one other than ``DEMOSHAPE_ROBOT_URL`` is attached without them.
"""

from __future__ import annotations

import re
from urllib.parse import urlsplit

from demoshape.robot.access import access_from_settings, robot_from_settings
from demoshape.settings import Settings
from demoshape.station.desk import AttachedRobot, Connector, RobotDesk
from demoshape.station.orders import StationRobot
from demoshape.study.errors import InvalidInputError

_HEX = "[0-9A-Fa-f]{1,4}"
# An IPv6 address in hexadecimal groups, "::" standing for one run of zero groups (RFC 4291
# 2.2, without the dotted IPv4 tail): exactly what urlsplit takes in brackets, in that form.
_IPV6 = "|".join(
    (
        f"(?:{_HEX}:){{7}}{_HEX}",
        *(f"(?:{_HEX}:){{1,{k}}}(?::{_HEX}){{1,{7 - k}}}" for k in range(1, 7)),
        f"(?:{_HEX}:){{1,7}}:",
        f":(?::{_HEX}){{1,7}}",
        "::",
    )
)
_HOST_PATTERN = rf"[A-Za-z0-9](?:[A-Za-z0-9.-]{{0,251}}[A-Za-z0-9])?|\[(?:{_IPV6})\]"
_HOST = re.compile(_HOST_PATTERN)
_PORT_PATTERN = (
    r"0*(?:[1-9][0-9]{0,3}|[1-5][0-9]{4}|6[0-4][0-9]{3}|65[0-4][0-9]{2}|655[0-2][0-9]|6553[0-5])"
)
ADDRESS_PATTERN = rf"^\s*[Tt][Cc][Pp][Ss]?://(?:{_HOST_PATTERN}):{_PORT_PATTERN}/?\??#?\s*$"
"""What :func:`checked_url` takes, as the API's document says it."""
_SCHEMES = (
    "a robot's address is tcp://HOST:PORT (NAOqi 2.5, port 9559) "
    "or tcps://HOST:PORT (NAOqi 2.9, port 9503)"
)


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


def checked_settings(settings: Settings) -> None:
    """Refuse (:class:`InvalidInputError` naming the variable) a ``DEMOSHAPE_ROBOT_URL`` or a
    ``DEMOSHAPE_ROBOT_ALLOWED`` entry that is no robot's address."""
    named = [("DEMOSHAPE_ROBOT_URL", settings.robot_url)] if settings.robot_url else []
    named += [
        (f"DEMOSHAPE_ROBOT_ALLOWED (its address {index})", url)
        for index, url in enumerate(settings.robot_allowed_urls, start=1)
    ]
    for variable, url in named:
        try:
            checked_url(url)
        except InvalidInputError as exc:  # the address is not repeated: it may hold a password
            raise InvalidInputError(variable, f"{variable}: {exc.message}") from None


def connector(settings: Settings) -> Connector:
    """How the process holding the robot makes one from an address: with ``settings``'
    credentials."""

    def connect(url: str) -> StationRobot:
        robot = robot_from_settings(settings, url)
        assert robot is not None
        return robot

    return connect


def attached(desk: RobotDesk) -> AttachedRobot:
    """The robot attached to the station now, without calling it."""
    return desk.attached()


def attach_from_settings(desk: RobotDesk, settings: Settings) -> None:
    """Attach ``DEMOSHAPE_ROBOT_URL``'s robot to ``desk``, if it is set (the start-up of the
    process that holds the robot)."""
    if settings.robot_url:
        desk.attach(checked_url(settings.robot_url))


def attach(desk: RobotDesk, settings: Settings, url: str) -> AttachedRobot:
    """Release the attached robot, if any, and attach the one at ``url`` (checked by
    :func:`checked_url`, and one of ``DEMOSHAPE_ROBOT_URL`` and ``DEMOSHAPE_ROBOT_ALLOWED``
    when that list is set); the robot connects on its own time, so one that does not answer
    shows as unavailable and the call returns at once."""
    address = checked_url(url)
    if not access_from_settings(settings).allows(address):
        raise InvalidInputError(
            "url",
            f"{address} is none of the server's robots: only DEMOSHAPE_ROBOT_URL and the "
            "addresses of DEMOSHAPE_ROBOT_ALLOWED may be attached",
        )
    return desk.attach(address)


def detach(desk: RobotDesk) -> AttachedRobot:
    """Release the attached robot, if any: its motion stopped, a recording ended with the
    arm's stiffness restored, its connection closed."""
    return desk.detach()
