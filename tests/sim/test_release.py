"""Release of the ball from a sampled hand path, along the task's direction."""

from __future__ import annotations

import math

import numpy as np
import pytest

from demoshape.sim.release import ReleaseModel, ReleaseRule, release_from_hand_path


def _path() -> np.ndarray:
    x = np.array([0.0, 0.0, 0.01, 0.05, 0.20, 0.26, 0.27, 0.27])
    return np.stack([x, np.full_like(x, -0.16), 1.0 + x / 2], axis=1)


FORWARD = ReleaseModel(period_s=0.05)


def test_releases_at_the_end_of_the_fastest_interval_along_the_throw() -> None:
    release = release_from_hand_path(_path(), FORWARD)
    assert release.index == 4
    assert release.time_s == pytest.approx(0.2)
    assert release.position == pytest.approx([0.20, -0.16, 1.10])
    assert release.velocity == pytest.approx([0.15 / 0.05, 0.0, 0.0])


def test_the_ball_leaves_along_the_throw_at_the_launch_elevation_with_the_push() -> None:
    model = ReleaseModel(period_s=0.05, push_speed_m_s=1.0, elevation_rad=math.radians(30))
    speed = 0.15 / 0.05 + 1.0
    velocity = release_from_hand_path(_path(), model).velocity
    assert velocity == pytest.approx([speed * math.cos(math.radians(30)), 0.0, speed / 2])


def test_a_backward_throw_releases_where_the_hand_moves_fastest_along_minus_x() -> None:
    path = _path()[::-1].copy()  # the hand moves along -x
    release = release_from_hand_path(path, ReleaseModel(period_s=0.05, direction=-1))
    assert release.index == 4
    assert release.velocity[0] == pytest.approx(-0.15 / 0.05)
    forward = release_from_hand_path(path, FORWARD)
    assert forward.velocity[0] == pytest.approx(0.0)  # nothing moves along +x


def test_a_fast_upward_move_does_not_release() -> None:
    path = _path()
    path[6, 2] += 0.5  # the hand jumps up between samples 5 and 6, barely moving forward
    assert release_from_hand_path(path, FORWARD).index == 4


def test_last_sample_releases_at_the_end() -> None:
    model = ReleaseModel(period_s=0.05, rule=ReleaseRule.LAST_SAMPLE)
    release = release_from_hand_path(_path(), model)
    assert release.index == 7
    assert release.velocity == pytest.approx([0.0, 0.0, 0.0])


def test_velocity_scales_with_the_time_base() -> None:
    slow = release_from_hand_path(_path(), ReleaseModel(period_s=0.1))
    fast = release_from_hand_path(_path(), FORWARD)
    assert fast.velocity == pytest.approx(2 * slow.velocity)


@pytest.mark.parametrize("path", [np.zeros((1, 3)), np.zeros((5, 2)), np.full((3, 3), np.nan)])
def test_rejects_bad_paths(path: np.ndarray) -> None:
    with pytest.raises(ValueError):
        release_from_hand_path(path, FORWARD)


@pytest.mark.parametrize(
    ("fields", "message"),
    [
        ({"period_s": 0.0}, "period"),
        ({"period_s": 0.1, "push_speed_m_s": -1.0}, "push"),
        ({"period_s": 0.1, "elevation_rad": 2.0}, "elevation"),
        ({"period_s": 0.1, "direction": 0}, "direction"),
    ],
)
def test_rejects_bad_release_models(fields: dict[str, float], message: str) -> None:
    with pytest.raises(ValueError, match=message):
        ReleaseModel(**fields)  # type: ignore[arg-type]
