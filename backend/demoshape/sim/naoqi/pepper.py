"""The simulated Pepper's state: base, right arm, stiffness, speech and posture.

The joint limits come from the pybullet Pepper (:func:`demoshape.sim.model.load_pepper`) and
the hand's pose from its kinematics (:func:`demoshape.sim.kinematics.hand_trajectory`), so the
robot reports what the rest of the app simulates. Every motion is a function of the clock
(:mod:`.sim_motion`); a blocking call waits on the clock until it ends or is superseded. Only
the right arm and the base are simulated: other joints, effectors and frames are refused.
"""

from __future__ import annotations

import threading

import numpy as np
import pybullet
from numpy.typing import ArrayLike, NDArray

from demoshape.core.trajectory import TRAJECTORY_JOINTS
from demoshape.sim.kinematics import hand_trajectory
from demoshape.sim.model import load_pepper
from demoshape.sim.naoqi.clock import SimClock
from demoshape.sim.naoqi.motion import ArmMotion, BaseMove, compose

ARM_CHAIN = "RArm"
FRAME_ROBOT = 2
POSTURE_SECONDS = 1.0
POSTURES: dict[str, tuple[float, ...]] = {
    "Stand": (1.56, -0.14, 1.22, 0.52, 0.0, 0.6),
    "StandInit": (1.56, -0.14, 1.22, 0.52, 0.0, 0.6),
    "StandZero": (0.0, -0.01, 0.0, 0.01, 0.0, 0.6),
    "Crouch": (1.56, -0.14, 1.22, 0.52, 0.0, 0.0),
}
"""Right-arm values (RShoulderPitch ... RHand) of the postures ALRobotPosture knows here."""


def joint_names(names: str | list[str]) -> list[str]:
    """NAOqi's names argument (a joint, ``RArm`` or a list of them) as joint names."""
    listed = [names] if isinstance(names, str) else list(names)
    joints: list[str] = []
    for name in listed:
        if name == ARM_CHAIN:
            joints.extend(TRAJECTORY_JOINTS)
        elif name in TRAJECTORY_JOINTS:
            joints.append(name)
        else:
            raise ValueError(f"the simulated robot has no joint or chain {name!r}")
    return joints


class SimPepper:
    """A Pepper that moves in simulated time; every method is safe from qi's threads."""

    def __init__(self, clock: SimClock, start_pose: ArrayLike = (0.0, 0.0, 0.0)) -> None:
        self.clock = clock
        client = pybullet.connect(pybullet.DIRECT)
        model = load_pepper(client)
        info = [
            pybullet.getJointInfo(model.body, model.joints[n], physicsClientId=client)
            for n in TRAJECTORY_JOINTS
        ]
        pybullet.disconnect(client)
        self._lower = np.array([i[8] for i in info])
        self._upper = np.array([i[9] for i in info])
        self._lock = threading.RLock()
        pose = np.asarray(start_pose, dtype=np.float64)
        self._base = BaseMove(pose, pose, 0.0, 0.0)
        self._arm = ArmMotion.hold(np.array(POSTURES["StandInit"]), 0.0)
        self._base_generation = 0
        self._arm_generation = 0
        self.stiffness = dict.fromkeys(TRAJECTORY_JOINTS, 1.0)
        self.spoken: list[str] = []
        self.posture = "StandInit"
        self.stops = 0
        self.angle_reads = 0
        self.played: ArmMotion | None = None

    def pose(self) -> NDArray[np.float64]:
        """The base's world pose (x, y, theta) now."""
        with self._lock:
            return self._base.at(self.clock.now())

    def moving(self) -> bool:
        """Whether a base move is under way."""
        with self._lock:
            return self.clock.now() < self._base.t1

    def arm(self) -> NDArray[np.float64]:
        """The right arm's six values now."""
        with self._lock:
            return self._arm.at(self.clock.now())

    def start_move(self, dx: float, dy: float, dtheta: float) -> tuple[int, float]:
        """Start moving by (dx, dy, dtheta) in the robot's frame; the move's id and end time."""
        with self._lock:
            start = self._base.at(self.clock.now())
            x, y, theta = (float(v) for v in start)
            self._base = BaseMove.towards(
                start, compose(x, y, theta, dx, dy, dtheta), self.clock.now()
            )
            self._base_generation += 1
            self.clock.wake()
            return self._base_generation, self._base.t1

    def wait_base(self, move: tuple[int, float]) -> bool:
        """Wait for a started move: True on arrival, False when stopped or superseded."""
        generation, end = move
        return self.clock.wait_until(end, lambda: self._base_generation != generation)

    def stop(self) -> None:
        """Stop the base where it is now."""
        with self._lock:
            here = self._base.at(self.clock.now())
            self._base = BaseMove(here, here, self.clock.now(), self.clock.now())
            self._base_generation += 1
            self.stops += 1
        self.clock.wake()

    def start_arm(self, motion: ArmMotion) -> tuple[int, float]:
        """Start the arm along ``motion`` (clipped to the joint limits); its id and end time."""
        clipped = ArmMotion(motion.times, np.clip(motion.values, self._lower, self._upper))
        with self._lock:
            self._arm = clipped
            self._arm_generation += 1
            self.clock.wake()
            return self._arm_generation, clipped.end

    def start_interpolation(self, motion: ArmMotion) -> tuple[int, float]:
        """Start a commanded interpolation as :meth:`start_arm`, kept as the last played one."""
        with self._lock:
            started = self.start_arm(motion)
            self.played = self._arm
            return started

    def wait_arm(self, motion: tuple[int, float]) -> bool:
        """Wait for a started arm motion: True when it ended, False when superseded."""
        generation, end = motion
        return self.clock.wait_until(end, lambda: self._arm_generation != generation)

    def interpolation(
        self, joints: list[str], angles: list[list[float]], times: list[list[float]]
    ) -> ArmMotion:
        """The arm's motion for ALMotion.angleInterpolation's keyframes (absolute angles)."""
        if any(self.stiffness[j] <= 0 for j in joints):
            raise ValueError("the joints are not stiff: set their stiffness before moving them")
        grid = np.unique(np.concatenate([[0.0], *[np.asarray(t, dtype=np.float64) for t in times]]))
        if grid[0] < 0 or len(grid) < 2:
            raise ValueError("keyframe times must be positive")
        now, current = self.clock.now(), self.arm()
        values = np.tile(current, (len(grid), 1))
        for joint, joint_angles, joint_times in zip(joints, angles, times, strict=True):
            column = TRAJECTORY_JOINTS.index(joint)
            keys_t = np.concatenate([[0.0], np.asarray(joint_times, dtype=np.float64)])
            keys_v = np.concatenate([[current[column]], np.asarray(joint_angles, dtype=np.float64)])
            if len(keys_t) != len(keys_v) or np.any(np.diff(keys_t) <= 0):
                raise ValueError(f"{joint}: one increasing time per angle")
            values[:, column] = np.interp(grid, keys_t, keys_v)
        return ArmMotion(now + grid, values)

    def hand_pose(self, frame: int) -> NDArray[np.float64]:
        """The right hand's pose (x, y, z, wx, wy, wz) in FRAME_ROBOT, the only frame here."""
        if frame != FRAME_ROBOT:
            raise ValueError("the simulated robot gives positions in FRAME_ROBOT (2) only")
        pose: NDArray[np.float64] = hand_trajectory(self.arm()[None, :])[0]
        return pose
