import numpy as np
import pytest

from demoshape.core.reward import deviation, reward
from demoshape.planning.problem import CollectionProblem
from demoshape.planning.transition import add_demonstrations, step, teacher_draw

PROBLEM = CollectionProblem((2, 1, 1), 0.5)


def test_a_batch_steps_like_its_rows_one_at_a_time() -> None:
    counts = np.array([[0, 0, 0], [1, 1, 0], [2, 1, 0]], dtype=np.int64)
    actions = np.array([2, 0, 1], dtype=np.int64)
    before = counts.copy()
    batch = step(PROBLEM, counts, actions, np.random.default_rng(7))
    np.testing.assert_array_equal(counts, before)  # the input is not modified
    one = np.random.default_rng(7)
    for m in range(3):
        row = step(PROBLEM, counts[m : m + 1], actions[m : m + 1], one)
        np.testing.assert_array_equal(row.counts[0], batch.counts[m])
        assert row.realised[0] == batch.realised[m] and row.rewards[0] == batch.rewards[m]
    assert batch.done.tolist() == [False, False, True]
    assert batch.counts.sum(axis=1).tolist() == [1, 3, 4]
    steps = batch.counts.sum(axis=1)
    expected = [reward(c, PROBLEM.target, int(t)) for c, t in zip(batch.counts, steps, strict=True)]
    np.testing.assert_array_equal(batch.rewards, expected)


def test_the_deviation_reward_is_paid_at_the_end_only() -> None:
    counts = np.array([[0, 0, 0], [2, 1, 0]], dtype=np.int64)
    moved = step(PROBLEM, counts, np.array([0, 2]), np.random.default_rng(1), "deviation")
    assert moved.rewards[0] == 0.0
    assert moved.rewards[1] == -deviation(moved.counts[1], PROBLEM.target)


def test_the_draw_inverts_the_cumulative_transition_mass() -> None:
    cumulative = PROBLEM.cumulative_transitions
    actions = np.zeros(4, dtype=np.int64)
    uniforms = np.array([0.0, cumulative[0, 0] - 1e-12, cumulative[0, 0], 1 - 1e-16])
    assert teacher_draw(cumulative, actions, uniforms).tolist() == [0, 0, 1, 2]
    counts = np.zeros((2, 3), dtype=np.int64)
    assert add_demonstrations(counts, np.array([2, 0])).tolist() == [[0, 0, 1], [1, 0, 0]]


def test_bad_batches_are_refused() -> None:
    rng = np.random.default_rng(0)
    empty = np.zeros((2, 3), dtype=np.int64)
    with pytest.raises(ValueError, match="not an interval"):
        step(PROBLEM, empty, np.array([0, 3]), rng)
    with pytest.raises(ValueError, match="not an interval"):
        step(PROBLEM, empty, np.array([-1, 0]), rng)
    with pytest.raises(ValueError, match="M x 3 counts"):
        step(PROBLEM, empty, np.array([0]), rng)
    with pytest.raises(ValueError, match="already holds all 4"):
        step(PROBLEM, np.array([[0, 0, 0], [2, 1, 1]]), np.array([0, 0]), rng)
