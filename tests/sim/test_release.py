"""Release of the ball from a sampled hand path."""

from __future__ import annotations

import numpy as np
import pytest

from demoshape.sim.release import ReleaseRule, release_from_hand_path


def _path() -> np.ndarray:
    x = np.array([0.0, 0.0, 0.01, 0.05, 0.20, 0.26, 0.27, 0.27])
    return np.stack([x, np.full_like(x, -0.16), 1.0 + x / 2], axis=1)


def test_releases_at_the_end_of_the_fastest_forward_interval() -> None:
    release = release_from_hand_path(_path(), period_s=0.05)
    assert release.index == 4
    assert release.time_s == pytest.approx(0.2)
    assert release.position == pytest.approx([0.20, -0.16, 1.10])
    assert release.velocity == pytest.approx([0.15 / 0.05, 0.0, 0.075 / 0.05])


def test_a_fast_upward_move_does_not_release() -> None:
    path = _path()
    path[6, 2] += 0.5  # the hand jumps up between samples 5 and 6, barely moving forward
    assert release_from_hand_path(path, period_s=0.05).index == 4


def test_last_sample_releases_at_the_end() -> None:
    release = release_from_hand_path(_path(), period_s=0.05, rule=ReleaseRule.LAST_SAMPLE)
    assert release.index == 7
    assert release.velocity == pytest.approx([0.0, 0.0, 0.0])


def test_velocity_scales_with_the_time_base() -> None:
    slow = release_from_hand_path(_path(), period_s=0.1)
    fast = release_from_hand_path(_path(), period_s=0.05)
    assert fast.velocity == pytest.approx(2 * slow.velocity)


@pytest.mark.parametrize("path", [np.zeros((1, 3)), np.zeros((5, 2)), np.full((3, 3), np.nan)])
def test_rejects_bad_paths(path: np.ndarray) -> None:
    with pytest.raises(ValueError):
        release_from_hand_path(path)


def test_rejects_a_non_positive_period() -> None:
    with pytest.raises(ValueError, match="period"):
        release_from_hand_path(_path(), period_s=0.0)
