"""A throw: replay a joint trajectory on Pepper's arm, release the ball, fly it, measure.

The arm is taken to reach each sampled joint value (kinematic replay; the paper's BC actions
are joint targets, §IV-B.1). The robot faces the world's +x axis from ``base_x``; the landing
distance is measured from its standing position along the task's direction (§IV-B.1): along
+x forward, along -x for the backward task, where the pybullet ball touches the floor. A ball
that lands on the wrong side of the robot has a negative distance; nothing clips it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from demoshape.sim.ballistics import TIME_STEP_S, BallFlightSimulator, Flight, projectile_landing
from demoshape.sim.kinematics import hand_positions, within_limits
from demoshape.sim.release import Release, release_from_hand_path
from demoshape.sim.resource import PybulletResource
from demoshape.sim.tasks import ThrowConfig, task_config

DEFAULT_CONFIG = task_config("forward")
"""The forward task's calibrated throw."""


@dataclass(frozen=True)
class ThrowOutcome:
    """Where a simulated throw landed, with its release, flight and hand path (world frame)."""

    landing_distance_m: float
    release: Release
    flight: Flight
    hand_path: NDArray[np.float64]


def _checked(joint_trajectory: ArrayLike) -> NDArray[np.float64]:
    q = np.asarray(joint_trajectory, dtype=np.float64)
    if q.ndim != 2 or q.shape[0] < 2 or q.shape[1] not in (5, 6):
        raise ValueError("a joint trajectory is n >= 2 rows of 5 arm joints (+ RHand)")
    if not np.all(np.isfinite(q)):
        raise ValueError("a joint trajectory must be finite")
    return q


def release_of(
    joint_trajectory: ArrayLike, config: ThrowConfig = DEFAULT_CONFIG, base_x: float = 0.0
) -> Release:
    """The ball's release for a joint trajectory (n x 5 or n x 6), in the world frame."""
    path = hand_positions(_checked(joint_trajectory), config.posture, base_x)
    return release_from_hand_path(path, config.release)


def closed_form_landing_distance(
    joint_trajectory: ArrayLike, config: ThrowConfig = DEFAULT_CONFIG
) -> float:
    """Landing distance (m, along the task) of a drag-free flight in closed form, no pybullet.

    Agrees with :meth:`BallisticSimulator.throw` to a few millimetres; used where many
    throws must be evaluated (inverting a throw, calibrating the time base).
    """
    release = release_of(joint_trajectory, config)
    point, _ = projectile_landing(release.position, release.velocity)
    return float(config.direction * point[0])


class BallisticSimulator(PybulletResource):
    """Throws the ball in pybullet from joint trajectories; owns a DIRECT client.

    For BC evaluation, pass the policy's 30 x 5 joint targets (an RHand column is optional).
    """

    def __init__(
        self, config: ThrowConfig = DEFAULT_CONFIG, time_step_s: float = TIME_STEP_S
    ) -> None:
        self.config = config
        self._flight = BallFlightSimulator(time_step_s)

    def throw(self, joint_trajectory: ArrayLike, base_x: float = 0.0) -> ThrowOutcome:
        """Replay ``joint_trajectory`` with the robot standing at ``base_x`` and fly the ball."""
        q = _checked(joint_trajectory)
        path = hand_positions(q, self.config.posture, base_x)
        release = release_from_hand_path(path, self.config.release)
        flight = self._flight.fly(release.position, release.velocity)
        return ThrowOutcome(
            landing_distance_m=float(self.config.direction * (flight.landing_point[0] - base_x)),
            release=release,
            flight=flight,
            hand_path=path,
        )

    def landing_distance(self, joint_trajectory: ArrayLike) -> float:
        """Landing distance (m) from the robot of a simulated throw of ``joint_trajectory``."""
        return self.throw(joint_trajectory).landing_distance_m

    def landing_within_limits(self, joint_trajectory: ArrayLike) -> float:
        """Landing distance (m) of ``joint_trajectory`` as the robot plays it: clamped to the
        arm's joint limits first (:func:`~demoshape.sim.kinematics.within_limits`)."""
        return self.landing_distance(within_limits(joint_trajectory))

    def close(self) -> None:
        """Release the pybullet client."""
        self._flight.close()
