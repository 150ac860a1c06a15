"""Planning on a grid of two features: the 1-D planners over the cells, the 1-D ones refused."""

from pathlib import Path

import numpy as np
import pytest

from demoshape.core.grid import grid_transition_matrix, target_counts
from demoshape.planning.adaptive import AdaptivePlanner, OraclePlanner
from demoshape.planning.baselines import GreedyPlanner
from demoshape.planning.cache import load_or_solve, policy_path
from demoshape.planning.collection_episodes import collect_active
from demoshape.planning.env import ActiveCollectionEnv
from demoshape.planning.evaluation import evaluate_planner
from demoshape.planning.exact import ExactPlanner, Objective, SolvedPolicy, solve
from demoshape.planning.problem import CollectionProblem
from demoshape.planning.registry import make_planner
from planning.test_exact import brute_force


def test_a_grid_problem_plans_over_cells_with_the_kronecker_matrix() -> None:
    problem = CollectionProblem((1,) * 6, 0.5, grid=(2, 3), second_sigma=0.8)
    assert problem.n_bins == 6 and problem.sigmas == (0.5, 0.8)
    np.testing.assert_array_equal(problem.transitions, grid_transition_matrix((2, 3), (0.5, 0.8)))
    assert problem.describe()["grid"] == [2, 3]
    assert CollectionProblem.from_description(problem.describe()) == problem


def test_one_sigma_stands_for_both_axes_and_a_one_dimensional_description_is_unchanged() -> None:
    assert CollectionProblem((1,) * 4, 0.5, grid=(2, 2)).sigmas == (0.5, 0.5)
    assert CollectionProblem((1, 2), 0.5).describe() == {
        "n_bins": 2,
        "horizon": 3,
        "sigma": 0.5,
        "target_counts": [1, 2],
    }


@pytest.mark.parametrize(
    ("counts", "grid", "message"),
    [((1,) * 5, (2, 3), "6 cells"), ((1,) * 6, (0, 6), "two axes"), ((1,) * 6, (2, 3, 1), "two")],
)
def test_a_grid_that_does_not_fit_the_counts_is_refused(
    counts: tuple[int, ...], grid: tuple[int, int], message: str
) -> None:
    with pytest.raises(ValueError, match=message):
        CollectionProblem(counts, 0.5, grid=grid)


def test_a_second_sigma_without_a_grid_or_not_positive_is_refused() -> None:
    with pytest.raises(ValueError, match="needs a grid"):
        CollectionProblem((1, 1), 0.5, second_sigma=0.5)
    with pytest.raises(ValueError, match="sigma"):
        CollectionProblem((1,) * 4, 0.5, grid=(2, 2), second_sigma=0.0)


@pytest.mark.parametrize("objective", list(Objective))
@pytest.mark.parametrize(
    ("counts", "grid", "sigmas"),
    [((1, 1, 1, 1), (2, 2), (0.5, 0.5)), ((1, 0, 1, 0, 1, 0), (2, 3), (0.4, 0.9))],
)
def test_the_exact_planner_on_tiny_grids_matches_brute_force(
    counts: tuple[int, ...],
    grid: tuple[int, int],
    sigmas: tuple[float, float],
    objective: Objective,
) -> None:
    problem = CollectionProblem(counts, sigmas[0], grid=grid, second_sigma=sigmas[1])
    policy = solve(problem, objective)
    solved = (
        policy.expected_deviation if objective is Objective.DEVIATION else policy.expected_return
    )
    assert solved == pytest.approx(brute_force(problem, objective), abs=1e-12)


def test_a_one_by_n_grid_solves_as_n_intervals() -> None:
    counts = (2, 1, 3, 2, 2)
    line = solve(CollectionProblem(counts, 0.6), Objective.DEVIATION)
    grid = solve(CollectionProblem(counts, 0.6, grid=(1, 5)), Objective.DEVIATION)
    assert grid.expected_deviation == line.expected_deviation
    assert grid.expected_return == line.expected_return
    for ours, theirs in zip(grid.actions, line.actions, strict=True):
        np.testing.assert_array_equal(ours, theirs)


def test_a_grid_policy_round_trips_through_its_file_and_the_cache(tmp_path: Path) -> None:
    problem = CollectionProblem(tuple(target_counts("uniform", (2, 2), 8)), 0.5, grid=(2, 2))
    policy = load_or_solve(problem, Objective.DEVIATION, tmp_path)
    assert policy_path(tmp_path, problem, Objective.DEVIATION).exists()
    loaded = SolvedPolicy.load(policy_path(tmp_path, problem, Objective.DEVIATION))
    assert loaded.problem == problem and loaded.checksum() == policy.checksum()
    line = CollectionProblem(problem.target_counts, 0.5)
    assert policy_path(tmp_path, line, "deviation") != policy_path(tmp_path, problem, "deviation")


def test_on_a_three_by_three_grid_exact_beats_greedy_and_the_simulation_agrees() -> None:
    problem = CollectionProblem(tuple(target_counts("normal", (3, 3), 9)), 0.5, grid=(3, 3))
    policy = solve(problem, Objective.DEVIATION)
    exact, _ = evaluate_planner(ExactPlanner(policy), problem, 400, seed=1)
    greedy, _ = evaluate_planner(GreedyPlanner(problem), problem, 400, seed=1)
    assert exact == pytest.approx(policy.expected_deviation, abs=0.02)
    assert exact < greedy


def test_the_greedy_planner_asks_for_the_emptiest_cell_when_the_teacher_is_precise() -> None:
    problem = CollectionProblem((1, 1, 1, 2, 1, 1), 0.05, grid=(2, 3))
    assert GreedyPlanner(problem).next_interval(np.array([1, 1, 1, 1, 1, 1])) == 3


def test_the_one_dimensional_planners_refuse_a_grid() -> None:
    problem = CollectionProblem((1,) * 4, 0.5, grid=(2, 2))
    with pytest.raises(ValueError, match="one feature"):
        AdaptivePlanner(problem)
    with pytest.raises(ValueError, match="one feature"):
        make_planner("adaptive", problem)
    with pytest.raises(ValueError, match="one feature"):
        OraclePlanner(problem, 0.0, 0.5)
    with pytest.raises(ValueError, match="one feature"):
        collect_active(GreedyPlanner(problem), problem, np.random.default_rng(0))


def test_the_gymnasium_env_collects_over_a_grids_cells() -> None:
    env = ActiveCollectionEnv((1, 1, 1, 1, 1, 1), 0.5, "deviation", grid=(2, 3), second_sigma=0.3)
    observation, _ = env.reset(seed=0)
    assert observation.shape == (6,) and env.action_space.n == 6
    done = False
    while not done:
        observation, _, done, _, info = env.step(5)
    assert observation.sum() == 6 and "deviation" in info
