"""What the study needs from a robot, whatever drives it: one interface and its vocabulary.

The interface (:class:`Robot`) is synchronous: each motion blocks until it is done, fails or
times out, so a caller that must not wait runs it on a thread of its own and reads
:attr:`Robot.state`, which never blocks. Positions are in the frame the adapter fixed when it
connected: x forward from where the robot stood then (the protocol's ``natural_base_x``), y to
its left, the heading relative to its heading then.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass
from enum import StrEnum
from typing import Protocol

import numpy as np
from numpy.typing import ArrayLike, NDArray

from demoshape.core.trajectory import TRAJECTORY_SAMPLES

RECORDING_PERIOD_S = 0.05
"""Time between two samples of a kinesthetic recording (20 Hz), resampled to 30 samples after.

The paper does not give its recording rate; the recordings' fitted time bases (0.09 s and
0.22 s a sample, :mod:`demoshape.sim.tasks`) are of the 30 resampled samples, so the raw rate
only needs to be fast enough to catch the throw's fast part."""
ARRIVAL_TOLERANCE_M = 0.01
"""How far from the instructed position a finished move may end."""


class RobotState(StrEnum):
    """What the robot is doing, as the adapter last saw it."""

    DISCONNECTED = "disconnected"
    CONNECTING = "connecting"
    CONNECTED = "connected"
    MOVING = "moving"
    RECORDING = "recording"
    PLAYING = "playing"
    UNAVAILABLE = "unavailable"


class RobotError(Exception):
    """A robot operation failed; the message says why, in the operator's words."""


class RobotUnavailableError(RobotError):
    """The robot cannot be reached (not connected, or the connection was lost)."""


class RobotBusyError(RobotError):
    """Another motion, recording or playback is under way."""


class MoveRefusedError(RobotError):
    """The instructed position is outside the travel limits (nothing moved)."""


class MoveFailedError(RobotError):
    """The move timed out, was stopped or ended away from the instructed position."""


@dataclass(frozen=True)
class TravelLimits:
    """How far the base may be sent, in the adapter's frame (m); by default it stays on its
    x axis (no sideways travel)."""

    x_min: float = -0.5
    x_max: float = 0.5
    y_min: float = 0.0
    y_max: float = 0.0

    def check(self, x: float, y: float) -> None:
        """Raise :class:`MoveRefusedError` unless (x, y) is a finite position within the limits."""
        if not (np.isfinite(x) and np.isfinite(y)):
            raise MoveRefusedError("the position must be a finite number of metres")
        if not self.x_min <= x <= self.x_max:
            raise MoveRefusedError(
                f"x = {x:.3f} m is outside [{self.x_min:.3f}, {self.x_max:.3f}] m"
            )
        if not self.y_min <= y <= self.y_max:
            raise MoveRefusedError(
                f"y = {y:.3f} m is outside the sideways limits [{self.y_min:.3f}, "
                f"{self.y_max:.3f}] m"
            )


@dataclass(frozen=True)
class Pose2D:
    """A base pose in the adapter's frame: metres and radians."""

    x: float
    y: float
    theta: float

    def distance_to(self, x: float, y: float) -> float:
        """Metres from this pose's position to (x, y)."""
        return float(np.hypot(self.x - x, self.y - y))


@dataclass(frozen=True)
class Trajectory:
    """A throw: ``joints`` (n, 6) in :data:`~demoshape.core.trajectory.TRAJECTORY_JOINTS`
    order, rad (RHand 0..1), and ``hand`` (n, 6), the right hand's pose in FRAME_ROBOT
    (x, y, z, wx, wy, wz)."""

    joints: NDArray[np.float64]
    hand: NDArray[np.float64]


def resample(
    samples: ArrayLike, times: ArrayLike, n: int = TRAJECTORY_SAMPLES
) -> NDArray[np.float64]:
    """Rows of ``samples`` taken at ``times``, linearly resampled to ``n`` evenly spaced times.

    One sample gives ``n`` copies of it; no sample is an error.
    """
    values = np.asarray(samples, dtype=np.float64)
    t = np.asarray(times, dtype=np.float64)
    if values.ndim != 2 or len(values) == 0 or len(t) != len(values):
        raise ValueError("resampling needs at least one sample and one time per sample")
    if len(values) == 1 or t[-1] <= t[0]:
        return np.repeat(values[:1], n, axis=0)
    grid = np.linspace(t[0], t[-1], n)
    return np.stack([np.interp(grid, t, column) for column in values.T], axis=1)


class Robot(Protocol):
    """A Pepper as the study drives it. Every method but :attr:`state` may block.

    Each call is safe from any thread; a second motion while one is under way raises
    :class:`RobotBusyError`. A failed or interrupted move is stopped and an interrupted
    recording restores the arm's stiffness before the error leaves the adapter.
    """

    @property
    def state(self) -> RobotState:
        """The current state, without waiting for the robot."""
        ...

    def connect(self) -> None:
        """Connect and fix the frame at the current pose; :class:`RobotUnavailableError` if not."""
        ...

    def disconnect(self) -> None:
        """Stop any motion, restore stiffness and close the connection."""
        ...

    def base_position(self) -> Pose2D:
        """The base's pose in the adapter's frame."""
        ...

    def move_base(
        self, x_offset: float, y_offset: float = 0.0, limits: TravelLimits | None = None
    ) -> Pose2D:
        """Move to (x, y) facing +x, within ``limits`` (default: the adapter's own), and wait
        for arrival; the pose reached."""
        ...

    def start_recording(self) -> None:
        """Make the right arm compliant and sample it until :meth:`stop_recording`."""
        ...

    def stop_recording(self) -> Trajectory:
        """Restore the arm's stiffness; the recording resampled to 30 samples."""
        ...

    def play(self, trajectory: ArrayLike, duration_s: float | None = None) -> None:
        """Move the arm through a (n, 6) joint trajectory (angle interpolation)."""
        ...

    def say(self, text: str) -> None:
        """Speak ``text``."""
        ...

    def go_to_posture(self, name: str) -> None:
        """Go to a predefined posture (``Stand``, ``StandInit``, ``Crouch``...)."""
        ...


@dataclass(frozen=True)
class Backoff:
    """Waits between reconnection attempts: ``first_s``, times ``factor`` each time, at most
    ``max_s``."""

    first_s: float = 0.5
    factor: float = 2.0
    max_s: float = 10.0

    def delays(self) -> Iterator[float]:
        """The waits, without end."""
        delay = self.first_s
        while True:
            yield delay
            delay = min(self.max_s, delay * self.factor)
