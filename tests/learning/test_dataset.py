import numpy as np
import pytest

from demoshape.learning.dataset import transitions
from learning.throwing_world import START, demo


def test_pairs_are_next_joint_targets() -> None:
    a, b = demo(0.2), demo(0.9)
    data = transitions([a, b])
    assert data.states.shape == (60, 4)
    assert data.actions.shape == (60, 5)
    np.testing.assert_array_equal(data.states[:30, :3], a.hand[:, :3])
    np.testing.assert_array_equal(data.states[30:, 3], np.full(30, b.landing_distance))
    np.testing.assert_array_equal(data.actions[:29], a.joints[1:, :5])
    np.testing.assert_array_equal(data.actions[29], a.joints[29, :5])
    np.testing.assert_allclose(data.initial_joints, START)
    assert len(data) == 60


def test_checksum_identifies_the_data() -> None:
    one = transitions([demo(0.2), demo(0.9)])
    assert one.checksum() == transitions([demo(0.2), demo(0.9)]).checksum()
    assert one.checksum() != transitions([demo(0.9), demo(0.2)]).checksum()


def test_rejects_empty_or_inconsistent_demonstrations() -> None:
    with pytest.raises(ValueError, match="no demonstrations"):
        transitions([])
    bad = demo(0.5)
    object.__setattr__(bad, "hand", bad.hand[:29])
    with pytest.raises(ValueError, match="matching"):
        transitions([bad])
