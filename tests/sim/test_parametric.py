"""The parametric throw and its inversion."""

from __future__ import annotations

import numpy as np
import pytest

from demoshape.core.trajectory import ARM_JOINTS, TRAJECTORY_SAMPLES
from demoshape.sim.parametric import (
    WIND_UP_STEPS,
    ThrowStyle,
    effort_for_distance,
    landing_range,
    swing_trajectory,
    task_style,
)
from demoshape.sim.tasks import UncalibratedTaskError, task_config
from demoshape.sim.throw_simulator import (
    BallisticSimulator,
    closed_form_landing_distance,
    release_of,
)
from demoshape.sim.urdf import joint_specs


def test_shape_and_joint_limits() -> None:
    specs = joint_specs()
    for effort in (0.0, 0.5, 1.0):
        q = swing_trajectory(effort)
        assert q.shape == (TRAJECTORY_SAMPLES, 6)
        for j, name in enumerate(ARM_JOINTS):
            assert np.all(q[:, j] >= specs[name].lower)
            assert np.all(q[:, j] <= specs[name].upper)


@pytest.mark.parametrize("task", ["forward", "backward"])
def test_release_is_at_the_release_pose_for_any_effort(task: str) -> None:
    style, config = task_style(task), task_config(task)
    for effort in (0.2, 0.6, 1.0):
        q = swing_trajectory(effort, style)
        release = release_of(q, config)
        assert release.index == style.swing_start + len(WIND_UP_STEPS)
        release_pitch = style.shoulder_pitch_rad + style.release_shift_rad * effort
        assert q[release.index, 0] == pytest.approx(release_pitch)
        assert q[release.index, 3] == pytest.approx(style.elbow_roll_rad)


@pytest.mark.parametrize("task", ["forward", "backward"])
def test_landing_grows_with_effort_and_covers_the_valid_area_and_the_unseen_targets(
    task: str,
) -> None:
    style, config = task_style(task), task_config(task)
    landings = [
        closed_form_landing_distance(swing_trajectory(e, style), config)
        for e in np.linspace(0, 1, 41)
    ]
    assert np.all(np.diff(landings) > 0)
    low, high = landing_range(style, config)
    assert low <= 0.31 and high > 2.0


@pytest.mark.parametrize("distance", [0.3, 0.75, 1.2, 1.5])
def test_inverted_throw_lands_at_the_distance(distance: float) -> None:
    effort = effort_for_distance(distance)
    q = swing_trajectory(effort)
    assert closed_form_landing_distance(q) == pytest.approx(distance, abs=1e-4)
    with BallisticSimulator() as sim:
        assert sim.landing_distance(q) == pytest.approx(distance, abs=0.01)


def test_unreachable_distances_clip_the_effort() -> None:
    assert effort_for_distance(-5.0) == 0.0
    assert effort_for_distance(50.0) == 1.0


def test_rejects_bad_effort_and_style() -> None:
    with pytest.raises(ValueError, match="effort"):
        swing_trajectory(1.5)
    with pytest.raises(ValueError, match="fit"):
        swing_trajectory(0.5, ThrowStyle(swing_start=27))


@pytest.mark.parametrize("distance", [0.4, 1.0, 1.9])
def test_a_backward_teacher_style_inverts_too(distance: float) -> None:
    style, config = task_style("backward"), task_config("backward")
    q = swing_trajectory(effort_for_distance(distance, style, config), style)
    with BallisticSimulator(config) as sim:
        assert sim.landing_distance(q) == pytest.approx(distance, abs=0.01)


def test_a_task_without_a_calibration_is_refused() -> None:
    with pytest.raises(UncalibratedTaskError, match="sideways"):
        task_style("sideways")
    with pytest.raises(UncalibratedTaskError, match="sideways"):
        task_config("sideways")
