"""A parametric throw of Pepper's right arm, per task, and its inversion for a landing distance.

The throw is sampled like the paper's recordings (30 samples, one every time base of the
task's release model): the arm holds a wind-up pose, swings the shoulder along the throw
while the elbow opens, with steps growing 0.5 : 1 : 8.5 up to the release pose (a flick: the
recorded throws often make their fastest move in a single sample), then follows through with
shrinking steps and holds. The fastest step ends at the release pose, so the task's release
rule releases the ball there; the swing's size (``effort``) sets the release speed and hence,
monotonically, the landing distance. Forward (:data:`FORWARD_STYLE`) the shoulder swings down
in front of the robot, the arm straightening; backward (:data:`BACKWARD_STYLE`) it swings up
and over. A harder throw lets go later in the swing (``release_shift_rad``): forward nearer
the horizontal, where the hand moves most along the throw; backward further over the head.
A weak backward throw thus lets go with the hand still in front of the robot, the only way a
backward throw lands short: the backward release model's push speed alone carries a ball
released overhead 0.8 m. The range each style reaches with its task's calibrated throw
(:func:`landing_range`): forward 0.22 m to 3.19 m, backward 0.30 m to 2.09 m.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from scipy.optimize import brentq

from demoshape.core.trajectory import ARM_JOINTS, TRAJECTORY_SAMPLES
from demoshape.sim.tasks import ThrowConfig, UncalibratedTaskError
from demoshape.sim.throw_simulator import DEFAULT_CONFIG, closed_form_landing_distance
from demoshape.sim.urdf import joint_specs

WIND_UP_STEPS = (0.5, 1.0, 8.5)
FOLLOW_THROUGH_STEPS = (2.0, 0.8, 0.2)


@dataclass(frozen=True)
class ThrowStyle:
    """A way to throw: the release pose, the swing's sizes and when the swing starts.

    Defaults (the forward throw): the arm raised in front of the shoulder, nearly straight
    at the release (RElbowYaw and RWristYaw as the paper's recorded throws hold them). At
    full effort the shoulder swings ``shoulder_swing_rad`` and the elbow opens
    ``elbow_swing_rad`` before the release; the release pose's shoulder pitch moves by
    ``release_shift_rad`` times the effort; the trajectory is clipped to the joint limits.
    """

    shoulder_pitch_rad: float = -1.4
    elbow_roll_rad: float = 0.10
    shoulder_swing_rad: float = 1.8
    elbow_swing_rad: float = 1.0
    release_shift_rad: float = 0.9
    shoulder_roll_rad: float = -0.01
    elbow_yaw_rad: float = 1.53
    wrist_yaw_rad: float = -1.51
    hand_opening: float = 0.0
    swing_start: int = 8


def _profile(effort: float, style: ThrowStyle) -> NDArray[np.float64]:
    """Swing progress per sample, 0 at the release pose, -effort at the wind-up pose."""
    wind = np.array(WIND_UP_STEPS) / sum(WIND_UP_STEPS)
    follow = np.array(FOLLOW_THROUGH_STEPS) / sum(WIND_UP_STEPS)
    steps = np.zeros(TRAJECTORY_SAMPLES - 1)
    start = style.swing_start
    steps[start : start + len(wind)] = wind
    steps[start + len(wind) : start + len(wind) + len(follow)] = follow
    progress = np.concatenate([[0.0], np.cumsum(steps)]) - 1.0
    return np.asarray(effort * progress, dtype=np.float64)


def swing_trajectory(effort: float, style: ThrowStyle = ThrowStyle()) -> NDArray[np.float64]:
    """The 30 x 6 joint trajectory (paper column order) of a throw with ``effort`` in [0, 1]."""
    if not 0.0 <= effort <= 1.0:
        raise ValueError("effort must lie in [0, 1]")
    latest_start = TRAJECTORY_SAMPLES - 1 - len(WIND_UP_STEPS) - len(FOLLOW_THROUGH_STEPS)
    if not 0 <= style.swing_start <= latest_start:
        raise ValueError("the swing must fit in the 30 samples")
    progress = _profile(effort, style)
    q = np.empty((TRAJECTORY_SAMPLES, 6))
    release_pitch = style.shoulder_pitch_rad + style.release_shift_rad * effort
    q[:, 0] = release_pitch + style.shoulder_swing_rad * progress
    q[:, 1] = style.shoulder_roll_rad
    q[:, 2] = style.elbow_yaw_rad
    q[:, 3] = style.elbow_roll_rad - style.elbow_swing_rad * progress
    q[:, 4] = style.wrist_yaw_rad
    q[:, 5] = style.hand_opening
    specs = joint_specs()
    for j, name in enumerate(ARM_JOINTS):
        q[:, j] = np.clip(q[:, j], specs[name].lower, specs[name].upper)
    return q


FORWARD_STYLE = ThrowStyle()
BACKWARD_STYLE = ThrowStyle(
    shoulder_pitch_rad=0.0,
    elbow_roll_rad=0.10,
    shoulder_swing_rad=-2.2,
    elbow_swing_rad=0.0,
    release_shift_rad=-2.0,
)
TASK_STYLES = {"forward": FORWARD_STYLE, "backward": BACKWARD_STYLE}


def task_style(task: str) -> ThrowStyle:
    """The parametric throw of a task ("forward" or "backward")."""
    try:
        return TASK_STYLES[task]
    except KeyError:
        raise UncalibratedTaskError(task) from None


def style_for(config: ThrowConfig) -> ThrowStyle:
    """The parametric throw that throws along ``config``'s direction."""
    return FORWARD_STYLE if config.direction > 0 else BACKWARD_STYLE


def landing_range(
    style: ThrowStyle = ThrowStyle(), config: ThrowConfig = DEFAULT_CONFIG
) -> tuple[float, float]:
    """Closed-form landing distances (m) at no effort and at full effort."""
    return (
        closed_form_landing_distance(swing_trajectory(0.0, style), config),
        closed_form_landing_distance(swing_trajectory(1.0, style), config),
    )


def effort_for_distance(
    distance_m: float, style: ThrowStyle = ThrowStyle(), config: ThrowConfig = DEFAULT_CONFIG
) -> float:
    """The effort whose throw lands at ``distance_m`` (closed form), clipped to [0, 1]."""
    low, high = landing_range(style, config)
    if distance_m <= low:
        return 0.0
    if distance_m >= high:
        return 1.0
    return float(
        brentq(
            lambda e: closed_form_landing_distance(swing_trajectory(e, style), config) - distance_m,
            0.0,
            1.0,
            xtol=1e-6,
        )
    )
