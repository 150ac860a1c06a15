"""The class solver against the per-state solver it replaced: the same floats, not just close.

Each case compares every layer's actions and both expected values with ``==``: a class whose
column differed from its vectors' columns by one rounding would show here.
"""

import numpy as np
import pytest

from demoshape.core.teacher import response_probabilities
from demoshape.planning import induction
from demoshape.planning.induction import Induction, backward_induction
from demoshape.planning.problem import CollectionProblem
from demoshape.planning.shortfalls import Shortfalls
from demoshape.planning.states import CountIndex
from planning.reference_induction import backward_induction_by_state


def assert_identical(ours: Induction, reference: Induction) -> None:
    assert len(ours.actions) == len(reference.actions)
    for layer, expected in zip(ours.actions, reference.actions, strict=True):
        assert layer.dtype == expected.dtype
        np.testing.assert_array_equal(layer, expected)
    assert ours.expected_deviation == reference.expected_deviation
    assert ours.expected_return == reference.expected_return


def random_cases(seed: int, count: int) -> list[tuple[np.ndarray, np.ndarray, int, str]]:
    """Targets with zeros and negative entries, response matrices with more actions than bins."""
    rng = np.random.default_rng(seed)
    cases = []
    for _ in range(count):
        n_bins = int(rng.integers(1, 7))
        remaining = rng.integers(-1, 4, n_bins)
        if remaining.sum() < 1:
            remaining[-1] += 1 - remaining.sum()
        horizon = int(np.maximum(remaining, 0).sum()) + int(rng.integers(0, 3))
        aims = np.linspace(-0.5, n_bins + 0.5, int(rng.integers(2, 2 * n_bins + 3)))
        responses = response_probabilities(aims, float(rng.uniform(0.2, 1.2)), n_bins)
        cases.append((remaining, responses, horizon, str(rng.choice(["deviation", "paper"]))))
    return cases


@pytest.mark.parametrize(
    ("target", "sigma"),
    [((2,) * 6, 0.5), ((1, 2, 3, 2, 1, 1, 2, 0), 0.8), ((10, 10, 10), 0.3), ((5, 3), 0.5)],
)
@pytest.mark.parametrize("objective", ["deviation", "paper"])
def test_paper_problems_are_solved_as_by_the_per_state_solver(
    target: tuple[int, ...], sigma: float, objective: str
) -> None:
    problem = CollectionProblem(target, sigma)
    args = (problem.target, problem.transitions, problem.horizon, objective)
    assert_identical(backward_induction(*args), backward_induction_by_state(*args))


@pytest.mark.parametrize("seed", range(4))
def test_random_plans_from_collected_counts_are_those_of_the_per_state_solver(seed: int) -> None:
    for remaining, responses, horizon, objective in random_cases(seed, 12):
        args = (remaining, responses, horizon, objective)
        assert_identical(backward_induction(*args), backward_induction_by_state(*args))


def test_a_grid_problem_is_solved_as_by_the_per_state_solver() -> None:
    grid = CollectionProblem((1, 2, 1, 0, 1, 1, 2, 0, 1), 0.6, (3, 3), 0.4)
    args = (grid.target, grid.transitions, grid.horizon, "paper")
    assert_identical(backward_induction(*args), backward_induction_by_state(*args))


def test_lone_columns_and_threads_keep_the_floats(monkeypatch: pytest.MonkeyPatch) -> None:
    problem = CollectionProblem((2, 1, 2, 0, 2, 1), 0.5)
    args = (problem.target, problem.transitions, problem.horizon, "paper")
    reference = backward_induction_by_state(*args)
    # Chunks of 5 leave one-column remainders; tasks of 10 put every layer on two threads.
    monkeypatch.setattr(induction, "_CHUNK", 5)
    monkeypatch.setattr(induction, "_TASK", 10)
    for workers in (1, 2):
        assert_identical(backward_induction(*args, workers=workers), reference)


@pytest.mark.parametrize("target", [(2, 0, 3, 1), (1,), (0, 4), (-1, 2, 2, -2, 1)])
def test_each_vector_gets_the_entry_of_its_shortfalls(target: tuple[int, ...]) -> None:
    steps = 5
    shortfalls = Shortfalls.build(np.array(target), steps)
    index = CountIndex(len(target), steps)
    digits = shortfalls.digits()
    for k in range(steps):
        vectors = index.unrank(k, np.arange(index.layer_size(k)))
        codes = shortfalls.by_vector(k, np.arange(shortfalls.size))
        np.testing.assert_array_equal(codes, shortfalls.code_of(vectors))
        np.testing.assert_array_equal(shortfalls.reachable(k, digits), np.unique(codes))
        lacking = np.maximum(np.array(target) - vectors, 0)
        np.testing.assert_array_equal(digits[:, codes].T, lacking)
        for i in range(len(target)):
            bumped = vectors.copy()
            bumped[:, i] += 1
            successors = shortfalls.successor_codes(digits)[i, codes]
            np.testing.assert_array_equal(successors, shortfalls.code_of(bumped))
