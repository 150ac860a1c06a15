"""Motions of the simulated Pepper as functions of simulated time (no integration steps).

The base goes in a straight line at its speed limit while it turns at its own, both ending
together at the commanded pose, which it then holds exactly; the arm follows piecewise-linear
keyframes. Evaluating a motion at any time is exact, so a stepped clock may jump.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

BASE_SPEED_M_S = 0.35
"""The simulated base's translation speed limit (Pepper's is about 0.55 m/s)."""
BASE_TURN_RAD_S = 1.0
"""The simulated base's rotation speed limit."""


def compose(
    x: float, y: float, theta: float, dx: float, dy: float, dtheta: float
) -> NDArray[np.float64]:
    """The world pose reached by moving (dx, dy, dtheta) in the frame of pose (x, y, theta)."""
    c, s = math.cos(theta), math.sin(theta)
    return np.array([x + c * dx - s * dy, y + s * dx + c * dy, wrap(theta + dtheta)])


def wrap(angle: float) -> float:
    """An angle in [-pi, pi)."""
    return (angle + math.pi) % (2 * math.pi) - math.pi


@dataclass(frozen=True)
class BaseMove:
    """From ``start`` to ``target`` (world x, y, theta) between ``t0`` and ``t1``."""

    start: NDArray[np.float64]
    target: NDArray[np.float64]
    t0: float
    t1: float

    @classmethod
    def towards(
        cls, start: NDArray[np.float64], target: NDArray[np.float64], t0: float
    ) -> BaseMove:
        """The move at the speed limits from ``start`` at ``t0``."""
        distance = float(np.hypot(*(target[:2] - start[:2])))
        turn = abs(wrap(float(target[2] - start[2])))
        return cls(start, target, t0, t0 + max(distance / BASE_SPEED_M_S, turn / BASE_TURN_RAD_S))

    def at(self, t: float) -> NDArray[np.float64]:
        """The pose at time ``t`` (the target, exactly, from ``t1`` on)."""
        if t >= self.t1:
            return self.target.copy()
        u = max(0.0, (t - self.t0) / (self.t1 - self.t0))
        turn = wrap(float(self.target[2] - self.start[2]))
        xy = self.start[:2] + u * (self.target[:2] - self.start[:2])
        return np.array([xy[0], xy[1], wrap(float(self.start[2]) + u * turn)])


@dataclass(frozen=True)
class ArmMotion:
    """Joint values ``values`` (k, 6) reached at times ``times`` (k,), linear in between."""

    times: NDArray[np.float64]
    values: NDArray[np.float64]

    @classmethod
    def hold(cls, values: NDArray[np.float64], t: float) -> ArmMotion:
        """Standing still at ``values`` from time ``t``."""
        return cls(np.array([t]), np.asarray(values, dtype=np.float64)[None, :])

    @property
    def end(self) -> float:
        """When the last keyframe is reached."""
        return float(self.times[-1])

    def at(self, t: float) -> NDArray[np.float64]:
        """The joint values at time ``t`` (the first before it starts, the last after)."""
        return np.array([np.interp(t, self.times, column) for column in self.values.T])
