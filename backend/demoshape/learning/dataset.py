"""Behavioural-cloning transitions from demonstrations (paper §IV-B.1).

State s_t = (x_t, y_t, z_t, x_targ): the right hand's position in the robot base frame at step
t and the target distance, here the demonstration's measured landing distance. Action a_t: the
five arm joint targets (RShoulderPitch, RShoulderRoll, RElbowYaw, RElbowRoll, RWristYaw).

The action at step t is the joint configuration of step t + 1, the next target the arm is sent
to; the last step's action is its own configuration (the arm holds its final pose). Each
30-step demonstration gives 30 pairs. With the joints of step t instead, the policy would
only learn inverse kinematics, and a closed-loop rollout would never leave its start pose.
"""

from __future__ import annotations

import hashlib
from collections.abc import Iterable
from dataclasses import dataclass
from typing import Protocol

import numpy as np
from numpy.typing import NDArray

from demoshape.core.trajectory import ARM_JOINTS

ACTION_SIZE = len(ARM_JOINTS)
STATE_SIZE = 4


class DemonstrationLike(Protocol):
    """What a demonstration must provide: landing distance, joint and hand trajectories."""

    @property
    def landing_distance(self) -> float:
        """Measured landing distance (m)."""
        ...

    @property
    def joints(self) -> NDArray[np.float64]:
        """Joint trajectory, steps x (at least the 5 arm joints)."""
        ...

    @property
    def hand(self) -> NDArray[np.float64]:
        """Hand trajectory, steps x (at least x, y, z)."""
        ...


@dataclass(frozen=True, eq=False)
class Transitions:
    """The (state, action) pairs of a pool of demonstrations, and where the arm started."""

    states: NDArray[np.float64]
    actions: NDArray[np.float64]
    initial_joints: NDArray[np.float64]

    def __post_init__(self) -> None:
        if self.states.ndim != 2 or self.states.shape[1] != STATE_SIZE:
            raise ValueError(f"states must be n x {STATE_SIZE}")
        if self.actions.shape != (self.states.shape[0], ACTION_SIZE):
            raise ValueError(f"actions must be n x {ACTION_SIZE}, one per state")
        if self.initial_joints.shape != (ACTION_SIZE,):
            raise ValueError(f"initial joints must have {ACTION_SIZE} values")

    def __len__(self) -> int:
        return int(self.states.shape[0])

    def checksum(self) -> str:
        """sha256 of the float64 states and actions (identifies the training data)."""
        digest = hashlib.sha256()
        for array in (self.states, self.actions):
            digest.update(np.ascontiguousarray(array, dtype="<f8").tobytes())
        return digest.hexdigest()


def transitions(demonstrations: Iterable[DemonstrationLike]) -> Transitions:
    """The pairs (s_t, a_t = q_{t+1}) of every demonstration, in order (module docstring).

    ``initial_joints`` is the mean first arm configuration, the rollout's default start.
    """
    states: list[NDArray[np.float64]] = []
    actions: list[NDArray[np.float64]] = []
    starts: list[NDArray[np.float64]] = []
    for demo in demonstrations:
        joints = np.asarray(demo.joints, dtype=np.float64)[:, :ACTION_SIZE]
        hand = np.asarray(demo.hand, dtype=np.float64)[:, :3]
        if joints.shape[0] != hand.shape[0] or joints.shape[0] < 2 or joints.shape[1] < ACTION_SIZE:
            raise ValueError("a demonstration needs matching joint and hand rows, at least 2")
        target = np.full((hand.shape[0], 1), float(demo.landing_distance))
        states.append(np.hstack([hand, target]))
        actions.append(np.vstack([joints[1:], joints[-1:]]))
        starts.append(joints[0])
    if not states:
        raise ValueError("no demonstrations to learn from")
    return Transitions(np.vstack(states), np.vstack(actions), np.mean(starts, axis=0))
