"""Flight of the paper's ball in pybullet (DIRECT mode) and its closed-form counterpart.

The ball (§IV-B.3) is 5 cm across and weighs 270 g. It flies without damping or air drag
(pybullet's default damping of 0.04 is set to 0). The floor is the plane z = 0: the ball
touches it when its centre comes down to its radius, and the contact instant is interpolated
linearly between the two simulation steps around it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pybullet
from numpy.typing import ArrayLike, NDArray

from demoshape.sim.resource import PybulletResource

BALL_DIAMETER_M = 0.05
BALL_RADIUS_M = BALL_DIAMETER_M / 2
BALL_MASS_KG = 0.270
GRAVITY_M_S2 = 9.81
TIME_STEP_S = 1.0 / 1000.0
"""Simulation step; semi-implicit Euler at 1 ms stays within 3 mm of the exact landing."""
MAX_FLIGHT_S = 10.0


@dataclass(frozen=True)
class Flight:
    """A simulated flight: sampled times and ball centres, and the contact with the floor."""

    times_s: NDArray[np.float64]
    positions: NDArray[np.float64]
    landing_time_s: float
    landing_point: NDArray[np.float64]


def projectile_landing(
    position: ArrayLike, velocity: ArrayLike, radius: float = BALL_RADIUS_M
) -> tuple[NDArray[np.float64], float]:
    """Closed-form point (ball centre) and time where a drag-free ball touches the floor."""
    p = np.asarray(position, dtype=np.float64)
    v = np.asarray(velocity, dtype=np.float64)
    height = p[2] - radius
    if height < 0:
        raise ValueError("the ball starts below the floor")
    t = (v[2] + math.sqrt(v[2] ** 2 + 2 * GRAVITY_M_S2 * height)) / GRAVITY_M_S2
    point = p + v * t + np.array([0.0, 0.0, -GRAVITY_M_S2 * t * t / 2])
    return point, t


class BallFlightSimulator(PybulletResource):
    """A private pybullet DIRECT client holding the ball; one flight at a time.

    Deterministic: every flight starts from a reset ball state in the same world.
    """

    def __init__(self, time_step_s: float = TIME_STEP_S) -> None:
        if not time_step_s > 0:
            raise ValueError("the time step must be positive")
        self.time_step_s = time_step_s
        self._client: int = pybullet.connect(pybullet.DIRECT)
        pybullet.setGravity(0, 0, -GRAVITY_M_S2, physicsClientId=self._client)
        pybullet.setTimeStep(time_step_s, physicsClientId=self._client)
        shape = pybullet.createCollisionShape(
            pybullet.GEOM_SPHERE, radius=BALL_RADIUS_M, physicsClientId=self._client
        )
        self._ball: int = pybullet.createMultiBody(
            baseMass=BALL_MASS_KG, baseCollisionShapeIndex=shape, physicsClientId=self._client
        )
        pybullet.changeDynamics(
            self._ball, -1, linearDamping=0.0, angularDamping=0.0, physicsClientId=self._client
        )

    def fly(self, position: ArrayLike, velocity: ArrayLike) -> Flight:
        """Fly the ball from ``position`` with ``velocity`` (world frame) until it lands."""
        start = np.asarray(position, dtype=np.float64)
        if start[2] < BALL_RADIUS_M:
            raise ValueError("the ball starts below the floor")
        c = self._client
        pybullet.resetBasePositionAndOrientation(self._ball, start.tolist(), (0, 0, 0, 1), c)
        pybullet.resetBaseVelocity(
            self._ball, np.asarray(velocity, dtype=np.float64).tolist(), (0, 0, 0), c
        )
        positions = [start]
        for _ in range(math.ceil(MAX_FLIGHT_S / self.time_step_s)):
            pybullet.stepSimulation(physicsClientId=c)
            now = np.array(pybullet.getBasePositionAndOrientation(self._ball, c)[0])
            positions.append(now)
            if now[2] <= BALL_RADIUS_M:
                break
        else:
            raise RuntimeError(f"the ball did not land within {MAX_FLIGHT_S} s")
        before, after = positions[-2], positions[-1]
        fraction = (before[2] - BALL_RADIUS_M) / (before[2] - after[2])
        steps = len(positions) - 1
        landing = before + fraction * (after - before)
        path = np.array(positions)
        path[-1] = landing
        times = np.arange(steps + 1, dtype=np.float64) * self.time_step_s
        times[-1] = (steps - 1 + fraction) * self.time_step_s
        return Flight(
            times_s=times,
            positions=path,
            landing_time_s=float(times[-1]),
            landing_point=landing,
        )

    def close(self) -> None:
        """Disconnect the pybullet client (idempotent)."""
        if self._client >= 0:
            pybullet.disconnect(physicsClientId=self._client)
            self._client = -1
