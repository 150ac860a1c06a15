from pathlib import Path

import numpy as np
import pytest

from demoshape.analysis import simulated_collection as sim
from demoshape.planning.problem import CollectionProblem

SMALL = CollectionProblem((2, 2, 2, 2), 0.5)


def test_pool_is_seeded_imbalanced_and_in_range() -> None:
    pool = sim.synthetic_pool(10, np.random.default_rng(1))
    again = sim.synthetic_pool(10, np.random.default_rng(1))
    np.testing.assert_array_equal(pool, again)
    assert pool.size == 40 and pool.min() >= 0 and pool.max() <= 10
    middle = np.count_nonzero((pool > 3.5) & (pool < 6.5))
    assert middle < 8


def test_exact_planner_beats_natural_collection_and_matches_its_expectation(
    tmp_path: Path,
) -> None:
    natural, _ = sim.run_planner("natural", SMALL, 200, 0, tmp_path)
    exact, _ = sim.run_planner("exact", SMALL, 2000, 0, tmp_path)
    from demoshape.planning.cache import load_or_solve

    expected = load_or_solve(SMALL, "deviation", tmp_path).expected_deviation
    assert exact["deviation_mean"] < natural["deviation_mean"] / 2
    stderr = exact["deviation_sd"] / np.sqrt(2000)
    assert abs(exact["deviation_mean"] - expected) < 4 * stderr
    assert len(exact["per_trial"]) == 2000


def test_runs_are_reproducible_by_seed(tmp_path: Path) -> None:
    first, _ = sim.run_planner("greedy", SMALL, 20, 7, tmp_path)
    second, _ = sim.run_planner("greedy", SMALL, 20, 7, tmp_path)
    other, _ = sim.run_planner("greedy", SMALL, 20, 8, tmp_path)
    assert first["per_trial"] == second["per_trial"]
    assert first["per_trial"] != other["per_trial"]


def test_unknown_planner_is_rejected(tmp_path: Path) -> None:
    with pytest.raises(ValueError, match="unknown planner"):
        sim.run_planner("oracle!", SMALL, 5, 0, tmp_path)


def test_natural_collection_needs_a_pool_larger_than_the_horizon() -> None:
    with pytest.raises(ValueError, match="pool"):
        sim.natural_trials(np.zeros(3), SMALL, 1, np.random.default_rng(0))


def test_paper_experiment_table_and_sweep_on_a_small_setting(tmp_path: Path) -> None:
    report, results, sweep = sim.paper_experiment(2, 12, tmp_path, n_bins=4, horizon=8)
    assert [r.kind for r in results] == ["uniform", "normal", "bimodal"]
    for kind, row in report["targets"].items():
        assert sum(row["target_counts"]) == 8
        assert row["active"]["mean"] < row["natural"]["mean"], kind
        assert row["test"]["df"] == 11
    for kind, by_sigma in sweep.items():
        assert list(by_sigma) == list(sim.SENSITIVITY_SIGMAS)
        expected = [e["expected"] for e in report["sensitivity"][kind]]
        assert expected == sorted(expected), "more teacher noise cannot help the optimum"
