"""Closed-loop rollout of a BC policy (paper §IV-B.5, testing).

Step 0 is the start pose q_0 with hand position fk(q_0). At every step t the policy maps
s_t = (fk(q_t), x_targ) to the next joint targets q_{t+1}, matching the training pairs of
:mod:`demoshape.learning.dataset`. The result has the layout of a recorded demonstration:
30 rows q_0 .. q_29 of the five arm joints.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from numpy.typing import ArrayLike, NDArray

from demoshape.core.trajectory import TRAJECTORY_SAMPLES
from demoshape.learning.bc import BCPolicy
from demoshape.learning.dataset import ACTION_SIZE

ForwardKinematics = Callable[[NDArray[np.float64]], ArrayLike]
"""Maps the 5 arm joint values (rad) to the right hand's (x, y, z) in the robot base frame."""


def rollout(
    policy: BCPolicy,
    target_distance: float,
    fk: ForwardKinematics,
    initial_joints: ArrayLike | None = None,
    steps: int = TRAJECTORY_SAMPLES,
) -> NDArray[np.float64]:
    """The ``steps`` x 5 joint trajectory the policy produces for ``target_distance``.

    ``initial_joints`` defaults to the policy's start pose (the training demonstrations' mean
    first configuration).
    """
    if steps < 1:
        raise ValueError("a rollout needs at least one step")
    start = policy.initial_joints if initial_joints is None else initial_joints
    q = np.asarray(start, dtype=np.float64).copy()
    if q.shape != (ACTION_SIZE,):
        raise ValueError(f"the start pose needs {ACTION_SIZE} joint values")
    trajectory = np.empty((steps, ACTION_SIZE), dtype=np.float64)
    trajectory[0] = q
    for t in range(1, steps):
        hand = np.asarray(fk(q), dtype=np.float64)
        if hand.shape != (3,) or not np.all(np.isfinite(hand)):
            raise ValueError("fk must return a finite (x, y, z)")
        q = policy.act(np.append(hand, target_distance))
        trajectory[t] = q
    return trajectory
