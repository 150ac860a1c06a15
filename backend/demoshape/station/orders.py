"""The vocabulary of the station's robot: goals, statuses, orders, lost recordings.

The vocabulary of the station's robot: what it needs of a robot, where it goes, what a
session shows of it, the recording orders its owner thread carries out, and the trace of a
recording that broke.

Orders are mutable (the owner sets ``done`` and ``error``), the price of handing a result
back across threads without a queue of replies; everything a session shows is frozen.
"""

from __future__ import annotations

import threading
from dataclasses import dataclass, field
from typing import Literal, Protocol

from demoshape.robot.adapter import ARRIVAL_TOLERANCE_M, Backoff, Robot, Trajectory, TravelLimits
from demoshape.study.records import RecordingLost


class StationRobot(Robot, Protocol):
    """A robot the station can reconnect (as :class:`~demoshape.robot.naoqi.NaoqiRobot`)."""

    url: str

    def reconnect(self, stop: threading.Event, backoff: Backoff = ...) -> bool:
        """Connect, retrying with ``backoff``, until connected (True) or ``stop`` (False)."""
        ...

    def stop_move(self) -> None:
        """Stop the base where it is (from any thread, while another waits on the move)."""
        ...


Recording = Literal["none", "recording", "recorded", "lost"]


@dataclass(frozen=True)
class Spot:
    """A base position (m): x forward, y to the robot's left, in the adapter's frame or the
    room's."""

    x: float
    y: float = 0.0

    def near(self, other: Spot | None) -> bool:
        """Whether ``other`` is within the arrival tolerance (1 cm) in x and in y."""
        return (
            other is not None
            and abs(self.x - other.x) <= ARRIVAL_TOLERANCE_M
            and abs(self.y - other.y) <= ARRIVAL_TOLERANCE_M
        )

    def minus(self, origin: Spot) -> Spot:
        """This position relative to ``origin``."""
        return Spot(self.x - origin.x, self.y - origin.y)

    def plus(self, offset: Spot) -> Spot:
        """This position moved by ``offset``."""
        return Spot(self.x + offset.x, self.y + offset.y)


@dataclass(frozen=True)
class Goal:
    """Where the followed session's instruction puts the robot and how far it may travel,
    both in the adapter's frame (the protocol's travel limits, which the adapter enforces)."""

    spot: Spot
    limits: TravelLimits


@dataclass
class Order:
    """A recording order for the owner thread; ``done`` is set with ``error`` (None: done)."""

    kind: Literal["start", "stop"]
    participant_id: int
    version: int
    done: threading.Event = field(default_factory=threading.Event)
    error: str | None = None


@dataclass(frozen=True)
class Held:
    """What is kept for the throw of the session at ``version``: the trajectory recorded for
    it, or (``trajectory`` None) ``lost``, why a recording under way for it broke."""

    participant_id: int
    version: int
    trajectory: Trajectory | None
    lost: RecordingLost | None = None


@dataclass(frozen=True)
class RobotStatus:
    """What a session shows of the robot: ``moving``, ``arrived``, ``connected`` (nothing of
    this session's to follow, or the move failed: ``problem`` says why) or ``unavailable``;
    the base's x in the room as the robot last reported it (None when unavailable), and its
    y over two features (None otherwise); and whether a kinesthetic recording is under way
    or held for the session's next throw."""

    state: str
    base_position_m: float | None
    problem: str | None = None
    recording: Recording = "none"
    base_position_y_m: float | None = None
