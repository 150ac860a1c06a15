"""Where the ball of a throw the simulated Pepper played would land (for its test service).

The played throw is the keyframes of an angleInterpolation after the arm's pose when the call
came (the lead-in to the first keyframe is not part of the throw). It is thrown in pybullet
with the task's calibrated release model (:mod:`demoshape.sim.tasks`), the model's time base
replaced by the keyframes' mean spacing, so a trajectory played at the task's fitted time base
lands exactly where the simulator evaluation puts it, and a faster playback throws further.
The price: the landing depends only on the keyframes, not on how the arm got between them.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from demoshape.sim.naoqi.motion import ArmMotion
from demoshape.sim.tasks import task_config
from demoshape.sim.throw_simulator import BallisticSimulator


def played_landing(played: ArmMotion, task: str) -> float:
    """Landing distance (m, along the task's direction from the robot) of a played throw."""
    if len(played.times) < 3:
        raise ValueError("the last interpolation had a single keyframe: no throw to fly")
    config = task_config(task)
    period = float(np.mean(np.diff(played.times[1:])))
    thrown = replace(config, release=replace(config.release, period_s=period))
    with BallisticSimulator(thrown) as simulator:
        return simulator.landing_distance(played.values[1:])
