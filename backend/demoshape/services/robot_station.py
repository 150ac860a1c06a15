"""The study station's robot: one owner thread drives it, requests only read what it saw.

The server process holds the robot's one connection. Its owner thread connects (reconnecting
with backoff when the connection is lost), moves the base to the position the followed
session's instruction gives, and after every reconnection moves it there again; a second
thread reads the base's position every ``poll_s``. A request never calls the robot: it
records what to follow (:meth:`RobotStation.follow`, a lock and a notify) and reads the
state the threads last saw, so an unreachable robot costs a request nothing.

The robot serves one session at a time: the participant whose session last received an
instruction while the robot is attached (any answer that carries an instruction: the session
read, a throw, a correction, a step of the session). Another dashboard reading another
participant's session therefore takes the robot over; the price of needing no explicit
"attach to this participant" step is that one station must show one participant at a time.

Positions: the adapter's frame starts where the robot stood when it first connected, which
is the protocol's ``natural_base_x``, so the adapter's x is the room's x minus it.
"""

from __future__ import annotations

import threading
from dataclasses import dataclass
from typing import TYPE_CHECKING, Protocol

from demoshape.robot.adapter import (
    ARRIVAL_TOLERANCE_M,
    Backoff,
    Robot,
    RobotBusyError,
    RobotError,
    RobotState,
    RobotUnavailableError,
)
from demoshape.robot.naoqi import robot_from_settings
from demoshape.settings import Settings
from demoshape.study.records import MovedBy
from demoshape.study.session import State
from demoshape.study.snapshot import SessionSnapshot

if TYPE_CHECKING:  # the context holds the station
    from demoshape.services.context import ServiceContext

_LOST = (RobotState.DISCONNECTED, RobotState.CONNECTING, RobotState.UNAVAILABLE)


class StationRobot(Robot, Protocol):
    """A robot the station can reconnect (as :class:`~demoshape.robot.naoqi.NaoqiRobot`)."""

    def reconnect(self, stop: threading.Event, backoff: Backoff = ...) -> bool:
        """Connect, retrying with ``backoff``, until connected (True) or ``stop`` (False)."""
        ...


@dataclass(frozen=True)
class RobotStatus:
    """What a session shows of the robot: ``moving``, ``arrived``, ``connected`` (nothing of
    this session's to follow, or the move failed: ``problem`` says why) or ``unavailable``;
    the base's x in the room as the robot last reported it (None when unavailable)."""

    state: str
    base_position_m: float | None
    problem: str | None = None


class RobotStation:
    """The robot attached to this server and the threads that own it."""

    def __init__(self, robot: StationRobot, backoff: Backoff | None = None, poll_s: float = 0.2):
        self.robot = robot
        self._backoff = backoff or Backoff(first_s=0.2, max_s=2.0)
        self._poll_s = poll_s
        self._changed = threading.Condition()
        self._stop = threading.Event()
        self._participant: int | None = None
        self._goal: float | None = None  # adapter frame
        self._arrived: float | None = None  # where the last move arrived, this connection
        self._failed: tuple[float, str] | None = None
        self._position: float | None = None
        self._threads = [
            threading.Thread(target=self._drive, name="robot-owner", daemon=True),
            threading.Thread(target=self._watch, name="robot-position", daemon=True),
        ]

    def start(self) -> None:
        """Start the threads (the owner connects on its own time)."""
        for thread in self._threads:
            thread.start()

    def stop(self) -> None:
        """Stop the threads and disconnect the robot (stopping any motion)."""
        self._stop.set()
        with self._changed:
            self._changed.notify_all()
        self.robot.disconnect()  # stops a move under way, so the owner returns at once
        for thread in self._threads:
            thread.join(timeout=30)
        self.robot.disconnect()  # the owner may have reconnected before it saw the stop

    def follow(self, participant_id: int, goal_m: float | None) -> None:
        """Serve ``participant_id`` from now on and move to ``goal_m`` (adapter frame; None:
        stay). Returns at once."""
        with self._changed:
            self._participant, self._goal = participant_id, goal_m
            self._changed.notify_all()

    def status(self, participant_id: int, natural_base_x: float) -> RobotStatus:
        """The robot as ``participant_id``'s session shows it, without calling the robot."""
        with self._changed:
            if self.robot.state in _LOST or self._position is None:
                return RobotStatus("unavailable", None)
            here = natural_base_x + self._position
            if participant_id != self._participant or self._goal is None:
                return RobotStatus("connected", here)
            if self._near(self._arrived, self._goal):
                return RobotStatus("arrived", here)
            if self._failed is not None and self._near(self._failed[0], self._goal):
                return RobotStatus("connected", here, self._failed[1])
            return RobotStatus("moving", here)

    def arrived_at(self, participant_id: int, goal_m: float) -> bool:
        """Whether the robot, serving ``participant_id``, arrived at ``goal_m`` (adapter frame)
        and has stayed connected since."""
        with self._changed:
            return (
                participant_id == self._participant
                and self.robot.state not in _LOST
                and self._near(self._arrived, goal_m)
            )

    @staticmethod
    def _near(a: float | None, b: float | None) -> bool:
        return a is not None and b is not None and abs(a - b) <= ARRIVAL_TOLERANCE_M

    def _drive(self) -> None:
        """The owner: keep connected, and move whenever the goal is not where it arrived."""
        while not self._stop.is_set():
            if self.robot.state in _LOST:
                self._forget()
                if not self.robot.reconnect(self._stop, self._backoff):
                    return
                self._read_position()
                continue
            goal = self._next_goal()
            if goal is not None:
                self._move(goal)

    def _next_goal(self) -> float | None:
        """The goal to move to once there is one (None after ``poll_s`` without one)."""
        with self._changed:
            self._changed.wait_for(lambda: self._pending() or self._stop.is_set(), self._poll_s)
            return self._goal if self._pending() else None

    def _pending(self) -> bool:
        goal = self._goal
        failed = self._failed is not None and self._near(self._failed[0], goal)
        return goal is not None and not failed and not self._near(self._arrived, goal)

    def _move(self, goal: float) -> None:
        try:
            pose = self.robot.move_base(goal)
        except RobotBusyError:
            self._stop.wait(self._poll_s)
            return
        except RobotUnavailableError:
            return  # the loop reconnects, then moves again
        except RobotError as exc:
            with self._changed:
                self._failed = (goal, str(exc))
            return
        with self._changed:
            self._arrived, self._failed, self._position = goal, None, pose.x

    def _forget(self) -> None:
        """A lost connection: the robot may have been moved by hand since it arrived."""
        with self._changed:
            self._arrived = self._failed = self._position = None

    def _watch(self) -> None:
        while not self._stop.wait(self._poll_s):
            if self.robot.state not in _LOST:
                self._read_position()

    def _read_position(self) -> None:
        try:
            x = self.robot.base_position().x
        except RobotError:
            return
        with self._changed:
            if self.robot.state not in _LOST:
                self._position = x


def _goal(snapshot: SessionSnapshot) -> float | None:
    """The instruction's base position in the adapter's frame (None: nothing to move to, as
    in a paused, withdrawn or finished session)."""
    base = snapshot.instruction.base_position_m
    if base is None or snapshot.view.state not in (State.FAMILIARISATION, State.BLOCK):
        return None
    return base - snapshot.view.protocol.geometry.natural_base_x


def attend(context: ServiceContext, snapshot: SessionSnapshot) -> RobotStatus | None:
    """Give the session's instruction to the station's robot, if one is attached, and the
    robot's status for that session (None without a robot). Never waits for the robot."""
    station = context.robot
    if station is None:
        return None
    participant_id = snapshot.participant.id
    station.follow(participant_id, _goal(snapshot))
    return station.status(participant_id, snapshot.view.protocol.geometry.natural_base_x)


def moved_by(
    context: ServiceContext,
    participant_id: int,
    position_m: float,
    natural_base_x: float,
    manual: bool,
) -> MovedBy:
    """How the robot got to ``position_m`` (room frame) for a throw submitted now: by hand
    when the experimenter says so, by itself when it reported arriving there, else
    unconfirmed."""
    if manual:
        return MovedBy.MANUAL
    station = context.robot
    if station is not None and station.arrived_at(participant_id, position_m - natural_base_x):
        return MovedBy.ROBOT
    return MovedBy.UNCONFIRMED


def attach(context: ServiceContext, settings: Settings) -> RobotStation | None:
    """Attach and start ``DEMOSHAPE_ROBOT_URL``'s robot to ``context`` (None when unset)."""
    robot = robot_from_settings(settings)
    if robot is None:
        return None
    station = RobotStation(robot)
    context.robot = station
    station.start()
    return station


def detach(context: ServiceContext) -> None:
    """Stop the attached robot's threads and disconnect it, if one is attached."""
    station, context.robot = context.robot, None
    if station is not None:
        station.stop()
