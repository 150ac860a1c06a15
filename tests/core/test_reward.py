import numpy as np
import pytest

from demoshape.core.reward import deviation, final_reward, intermediate_reward, reward

TARGET = [2, 2, 2]


def test_intermediate_reward_penalises_overshoot_only() -> None:
    assert intermediate_reward([0, 0, 0], TARGET) == 0
    assert intermediate_reward([4, 1, 0], TARGET) == -2
    assert intermediate_reward([3, 3, 0], TARGET) == -2


def test_final_reward_is_minus_the_l1_gap() -> None:
    assert final_reward([2, 2, 2], TARGET) == 0
    assert final_reward([4, 1, 1], TARGET) == -4


def test_reward_switches_to_the_final_one_at_the_horizon() -> None:
    counts = [3, 2, 0]
    assert reward(counts, TARGET, 5) == -1
    assert reward(counts, TARGET, 6) == -3


def test_deviation_is_eq_6() -> None:
    assert deviation([2, 2, 2], TARGET) == 0
    assert deviation([6, 0, 0], TARGET) == pytest.approx(8 / 12)
    np.testing.assert_allclose(deviation([[6, 0, 0], [3, 2, 1]], TARGET), [8 / 12, 2 / 12])


def test_mismatched_lengths_are_rejected() -> None:
    with pytest.raises(ValueError, match="intervals"):
        deviation([1, 2], TARGET)
