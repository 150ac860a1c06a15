"""The animation of one throw: the arm's swing, the ball's flight, the move to the next spot.

Timeline from the moment a throw is drawn: the arm replays the joint trajectory (one sample
every time base of the simulator's release model), the ball leaves the hand at the
release and flies the simulated (pybullet) flight of that trajectory; without a trajectory it
flies a parabola from the drawn hand (the arm at rest, :func:`rest_hand`) to the measured
landing point. Then the arm
returns to rest while the base drives to the next commanded position (in x and, over two
features, in y: the drive is drawn straight at one speed).

The simulated throws are the forward task's, along the robot's +x axis. For a task thrown
against x (direction -1) the robot is drawn turned around at its base position, so that arm,
flight and landing area agree: the flight is mirrored about the base. The price: a backward
recording is drawn as if it were thrown forward, with the forward task's time base.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cache

import numpy as np
from numpy.typing import NDArray

from demoshape.sim.ballistics import BALL_RADIUS_M
from demoshape.sim.kinematics import hand_positions
from demoshape.sim.throw_simulator import DEFAULT_CONFIG, BallisticSimulator
from demoshape.viz.state import LatestThrow

REST_ARM = np.array([1.55, -0.12, 1.2, 0.52, 0.0, 0.6])
"""The right arm hanging at rest (RShoulderPitch ... RHand)."""
MOVE_SPEED_M_S = 0.3
"""How fast the base is drawn driving to its next position."""
MIN_MOVE_S = 0.6
"""Shortest drawn move (also the time the arm takes back to rest)."""
FLIGHT_SAMPLES = 40
"""Points kept of a flight for drawing (the simulation steps every millisecond)."""
_PARABOLA_APEX_M = 0.25
_PARABOLA_TIME_S = 0.6


@dataclass(frozen=True)
class Pose:
    """The drawn robot and ball at one instant (``ball`` None: still in the hand).

    ``yaw`` (rad) turns the robot about z: 0 faces +x, pi faces -x; ``base_y`` is its sideways
    position (0 over one feature).
    """

    base_x: float
    yaw: float
    arm: NDArray[np.float64]
    ball: NDArray[np.float64] | None
    base_y: float = 0.0


def facing(direction: int) -> float:
    """The yaw of a robot throwing in ``direction`` along x."""
    return 0.0 if direction > 0 else float(np.pi)


@dataclass(frozen=True)
class Motion:
    """A throw from ``throw_base_m``, then the move to ``next_base_m`` facing ``next_direction``
    (``throw_base_y_m`` and ``next_base_y_m``: the robot's y then and after, over two features)."""

    direction: int
    throw_base_m: float
    next_base_m: float
    next_direction: int
    arm: NDArray[np.float64]
    flight_times_s: NDArray[np.float64]
    flight_positions: NDArray[np.float64]
    period_s: float = DEFAULT_CONFIG.release.period_s
    throw_base_y_m: float = 0.0
    next_base_y_m: float = 0.0

    @property
    def throw_end_s(self) -> float:
        """When both the swing and the flight are over."""
        swing = (len(self.arm) - 1) * self.period_s
        flight = float(self.flight_times_s[-1]) if len(self.flight_times_s) else 0.0
        return max(swing, flight)

    @property
    def move_s(self) -> float:
        """How long the drive to the next position takes."""
        turn = 0.0 if self.direction == self.next_direction else 2 * MIN_MOVE_S
        drive = float(
            np.hypot(self.next_base_m - self.throw_base_m, self.next_base_y_m - self.throw_base_y_m)
        )
        return max(MIN_MOVE_S, turn, drive / MOVE_SPEED_M_S)

    @property
    def duration_s(self) -> float:
        """The whole animation's length."""
        return self.throw_end_s + self.move_s

    def pose_at(self, t: float) -> Pose:
        """The pose ``t`` seconds into the animation (clamped to its ends)."""
        ball: NDArray[np.float64] | None = None
        if len(self.flight_times_s) and t >= self.flight_times_s[0]:
            ball = np.array(
                [np.interp(t, self.flight_times_s, self.flight_positions[:, k]) for k in range(3)]
            )
        if t <= self.throw_end_s:
            sample = min(t / self.period_s, len(self.arm) - 1)
            rows = np.arange(len(self.arm))
            arm = np.array([np.interp(sample, rows, self.arm[:, k]) for k in range(6)])
            return Pose(self.throw_base_m, facing(self.direction), arm, ball, self.throw_base_y_m)
        s = min((t - self.throw_end_s) / self.move_s, 1.0)
        eased = 0.5 - 0.5 * np.cos(np.pi * s)
        arm_s = min((t - self.throw_end_s) / MIN_MOVE_S, 1.0)
        arm = self.arm[-1] + (REST_ARM - self.arm[-1]) * arm_s
        base = self.throw_base_m + (self.next_base_m - self.throw_base_m) * float(eased)
        base_y = self.throw_base_y_m + (self.next_base_y_m - self.throw_base_y_m) * float(eased)
        start, end = facing(self.direction), facing(self.next_direction)
        return Pose(base, start + (end - start) * float(eased), arm, ball, base_y)


def _world(
    local: NDArray[np.float64], base_x: float, base_y: float, direction: int
) -> NDArray[np.float64]:
    """Points of the robot's frame at the origin, placed at (``base_x``, ``base_y``) facing
    ``direction``."""
    world = np.array(local, dtype=np.float64)
    world[:, 0] = base_x + direction * local[:, 0]
    world[:, 1] = base_y + direction * local[:, 1]
    return world


def _thinned(
    times: NDArray[np.float64], positions: NDArray[np.float64]
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    keep = np.unique(np.linspace(0, len(times) - 1, FLIGHT_SAMPLES).round().astype(int))
    return times[keep], positions[keep]


@cache
def rest_hand() -> tuple[float, float, float]:
    """Where the drawn robot's right hand is (robot frame) with the arm at :data:`REST_ARM`."""
    x, y, z = hand_positions(REST_ARM)[0]
    return (float(x), float(y), float(z))


def parabola(
    landing_distance_m: float, release: tuple[float, float, float]
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Times and points (robot frame) of a drawn arc from ``release`` to the landing."""
    s = np.linspace(0.0, 1.0, FLIGHT_SAMPLES)
    start = np.asarray(release, dtype=np.float64)
    end = np.array([landing_distance_m, start[1], BALL_RADIUS_M])
    points = start + s[:, None] * (end - start)
    points[:, 2] += 4 * _PARABOLA_APEX_M * s * (1 - s)
    return s * _PARABOLA_TIME_S, points


def throw_motion(
    throw: LatestThrow,
    next_base_m: float,
    next_direction: int,
    simulator: BallisticSimulator,
    next_base_y_m: float = 0.0,
) -> Motion:
    """The animation of ``throw``, then the move to (``next_base_m``, ``next_base_y_m``) facing
    ``next_direction``."""
    times = np.zeros(0)
    local = np.zeros((0, 3))
    if throw.joints is not None:
        arm = np.asarray(throw.joints, dtype=np.float64)
        outcome = simulator.throw(arm)
        times, local = _thinned(
            outcome.release.time_s + outcome.flight.times_s, outcome.flight.positions
        )
    else:
        arm = REST_ARM[None, :].copy()
        if throw.landing_distance_m is not None:
            times, local = parabola(throw.landing_distance_m, rest_hand())
    positions = _world(local, throw.base_position_m, throw.base_position_y_m, throw.direction)
    return Motion(
        throw.direction,
        throw.base_position_m,
        next_base_m,
        next_direction,
        arm,
        times,
        positions,
        simulator.config.release.period_s,
        throw_base_y_m=throw.base_position_y_m,
        next_base_y_m=next_base_y_m,
    )


def move_motion(
    from_direction: int,
    from_base_m: float,
    to_direction: int,
    to_base_m: float,
    ys: tuple[float, float] = (0.0, 0.0),
) -> Motion:
    """Only the drive (and turn) from one position to another, the arm at rest; ``ys`` are the
    robot's y before and after (over two features)."""
    rest = REST_ARM[None, :].copy()
    return Motion(
        from_direction,
        from_base_m,
        to_base_m,
        to_direction,
        rest,
        np.zeros(0),
        np.zeros((0, 3)),
        throw_base_y_m=ys[0],
        next_base_y_m=ys[1],
    )
