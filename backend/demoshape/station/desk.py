"""The station's robot as the use cases reach it: a desk that holds at most one attached robot.

The use cases never hold a :class:`RobotStation` themselves: they ask the context's desk, whose
every call answers the case of no robot attached (no status, not arrived, nothing held, an
order refused). One process holds the robot (its connection and its threads) in a
:class:`LocalDesk`: the server's, or under ``serve --workers K`` the parent process, whose
workers reach it through :class:`~demoshape.station.link.RemoteDesk` with the same
methods. That is why every argument and answer here is a small frozen value.

The design and its trade-offs: ``docs/design/station-desk.md``.
"""

from __future__ import annotations

import secrets
import threading
from collections.abc import Callable
from dataclasses import dataclass
from typing import Literal, Protocol

from demoshape.station.orders import Goal, Held, RobotStatus, Spot, StationRobot
from demoshape.station.owner import RobotStation
from demoshape.study.errors import StateConflictError

RecordingOrder = Literal["start", "stop"]
Connector = Callable[[str], StationRobot]
"""The robot at a checked address, not yet connected (with the settings' credentials)."""


@dataclass(frozen=True)
class AttachedRobot:
    """The station's robot: its address and the adapter's state (both None: none attached)."""

    url: str | None
    state: str | None


@dataclass(frozen=True)
class Attendance:
    """A session as the robot follows it: whose it is and at which version, where its
    instruction puts the robot (None: stay), whether it takes throws now, where the adapter's
    frame starts in the room, and whether the protocol has a lateral feature."""

    participant_id: int
    version: int
    goal: Goal | None
    active: bool
    origin: Spot
    lateral: bool


class RobotDesk(Protocol):
    """What the use cases ask of the station's robot; each answers for no robot attached."""

    @property
    def run(self) -> str:
        """The name of the desk that holds recordings for this server run (32 hex digits)."""
        ...

    @property
    def might_record(self) -> bool:
        """False only when no recording can be under way (no robot attached here)."""
        ...

    def attached(self) -> AttachedRobot:
        """The robot attached now, without calling it."""
        ...

    def attach(self, url: str) -> AttachedRobot:
        """Release the attached robot, if any, and attach the one at the checked ``url``."""
        ...

    def detach(self) -> AttachedRobot:
        """Release the attached robot, if any."""
        ...

    def attend(self, session: Attendance) -> RobotStatus | None:
        """Have the robot follow ``session``; its status for it (None without a robot)."""
        ...

    def arrived_at(self, participant_id: int, spot: Spot) -> bool:
        """Whether the robot, serving ``participant_id``, arrived at ``spot`` and stayed
        connected since (False without a robot)."""
        ...

    def order(self, kind: RecordingOrder, participant_id: int, version: int) -> None:
        """Start or stop a recording; :class:`StateConflictError` when it cannot be done."""
        ...

    def finish_recording(self, participant_id: int) -> None:
        """End ``participant_id``'s recording under way, if any, keeping it for the throw."""
        ...

    def held(self, participant_id: int, version: int) -> Held | None:
        """The trajectory recorded for the session at ``version``, or why a recording under
        way for it broke (None: neither)."""
        ...

    def close(self) -> None:
        """Let go of the desk when the process stops."""
        ...


class LocalDesk:
    """The desk of the process that holds the robot: at most one :class:`RobotStation`."""

    def __init__(self, connect: Connector | None) -> None:
        """A desk attaching robots through ``connect`` (None: this process attaches none)."""
        self._connect = connect
        self._station: RobotStation | None = None
        self._attaching = threading.Lock()
        self._carried: dict[int, Held] = {}  # what released stations kept, per participant
        self._run = secrets.token_hex(16)

    @property
    def run(self) -> str:
        """This desk's name, drawn when it was made."""
        return self._run

    @property
    def might_record(self) -> bool:
        """Whether a robot is attached (only then can a recording be under way)."""
        return self._station is not None

    @property
    def in_use(self) -> bool:
        """Whether a robot is attached or a released one kept something for a throw."""
        return self._station is not None or bool(self._carried)

    def attached(self) -> AttachedRobot:
        """The robot attached now, without calling it."""
        station = self._station
        if station is None:
            return AttachedRobot(None, None)
        return AttachedRobot(station.robot.url, station.robot.state.value)

    def attach(self, url: str) -> AttachedRobot:
        """Release the attached robot, if any, and attach the one at ``url``; its thread
        connects on its own time, so a robot that does not answer shows as unavailable and
        the call returns at once."""
        if self._connect is None:
            raise StateConflictError("this process attaches no robot")
        robot = self._connect(url)
        with self._attaching:
            self._release()
            station = RobotStation(robot)
            self._station = station
            station.start()
        return self.attached()

    def detach(self) -> AttachedRobot:
        """Release the attached robot, if any: its motion stopped, a recording ended with the
        arm's stiffness restored, its connection closed."""
        with self._attaching:
            self._release()
        return self.attached()

    def _release(self) -> None:
        station, self._station = self._station, None
        if station is not None:
            for kept in station.stop():
                self._carried[kept.participant_id] = kept

    def attend(self, session: Attendance) -> RobotStatus | None:
        """Have the robot follow ``session`` and return its status for it (never waits for
        the robot; None without one)."""
        station = self._station
        if station is None:
            return None
        station.follow(session.participant_id, session.goal, session.active)
        return station.status(
            session.participant_id, session.version, session.origin, session.lateral
        )

    def arrived_at(self, participant_id: int, spot: Spot) -> bool:
        """Whether the robot, serving ``participant_id``, arrived at ``spot``."""
        station = self._station
        return station is not None and station.arrived_at(participant_id, spot)

    def order(self, kind: RecordingOrder, participant_id: int, version: int) -> None:
        """Have the robot start or stop the recording (bounded wait); 409 material
        (:class:`StateConflictError`) without a robot or when it cannot."""
        station = self._station
        if station is None:
            raise StateConflictError("no robot is attached to this station")
        if kind == "start":  # what a released station kept for them is superseded
            self._carried.pop(participant_id, None)
        station.order(kind, participant_id, version)

    def finish_recording(self, participant_id: int) -> None:
        """End ``participant_id``'s recording under way, if any (bounded wait)."""
        station = self._station
        if station is not None:
            station.finish_recording(participant_id)

    def held(self, participant_id: int, version: int) -> Held | None:
        """The trajectory recorded for the session at ``version``, or why a recording under
        way for it broke, by the attached station or else a released one (None: neither)."""
        station = self._station
        held = None if station is None else station.held(participant_id, version)
        carried = self._carried.get(participant_id)
        if held is None and carried is not None and carried.version == version:
            return carried
        return held

    def close(self) -> None:
        """Release the attached robot: the process that holds it is stopping."""
        self.detach()
