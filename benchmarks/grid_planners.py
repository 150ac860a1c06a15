"""PPO against greedy, natural collection and (where it is solvable) the exact optimum on a grid.

Trains PPO (the documented default budget unless ``--episodes``) for the uniform target over the
grid, sigma_d = 0.5 per axis, then reports two things:

* the expected e_dev of PPO and greedy by Monte Carlo over ``--episodes-eval`` episodes with
  common random numbers (``planning.evaluation``); the exact policy's value is exact, so PPO's
  gap to the optimum is ``ppo.mean / exact_expected``;
* the simulated experiment's table as ``simulate --grid`` prints it (``analysis.simulated_grid``):
  e_dev mean (population SD) over ``--trials`` trials of natural collection, greedy, PPO and
  exact, the active planners meeting the same teacher draws, and the paired t-tests (Cohen's d)
  natural vs PPO, greedy vs PPO and PPO vs exact.

Natural collection subsamples T of the stated pool of 40; when T exceeds the pool it draws T
with replacement from it (the pool as the teachers' own distribution): the price is that such a
trial may repeat a demonstration, which a real pool would not.
Usage:
    PYTHONPATH=backend:benchmarks:tests .venv/bin/python benchmarks/grid_planners.py 3x3 18 \
        [--episodes E] [--no-exact] [--episodes-eval M] [--trials K] [--seed S]
"""

from __future__ import annotations

import argparse
import json
import os
import time
from datetime import UTC, datetime
from typing import Any

import numpy as np
from numpy.typing import NDArray


def _natural(problem: Any, trials: int, seed: int) -> NDArray[np.float64]:
    """Natural collection's e_dev per trial (subsampled, or with replacement past the pool)."""
    from demoshape.analysis import simulated_grid
    from demoshape.core.reward import deviation

    pool_rng, run_rng = (np.random.default_rng(s) for s in np.random.SeedSequence(seed).spawn(2))
    pool = simulated_grid.grid_pool(problem.grid, pool_rng)
    if problem.horizon <= len(pool):
        return simulated_grid.natural_deviations(pool, problem, trials, run_rng)
    out = []
    for _ in range(trials):
        chosen = pool[run_rng.choice(len(pool), problem.horizon, replace=True)]
        cells = simulated_grid.cells_of(chosen, problem.grid)
        out.append(float(deviation(np.bincount(cells, minlength=problem.n_bins), problem.target)))
    return np.array(out)


def _table(planners: dict[str, Any], problem: Any, trials: int, seed: int) -> dict[str, Any]:
    """Each condition's mean (SD) over the trials and the paired tests against PPO."""
    from demoshape.analysis.simulated_grid import active_deviations
    from demoshape.analysis.stats import paired, summarise

    devs = {"natural": _natural(problem, trials, seed)}
    for name, planner in planners.items():
        rng = np.random.default_rng(np.random.SeedSequence([seed, 0]))
        devs[name] = active_deviations(planner, problem, trials, rng)
    table: dict[str, Any] = {name: summarise(d).as_dict() for name, d in devs.items()}
    table["natural_vs_ppo"] = paired(devs["natural"], devs["ppo"]).as_dict()
    table["greedy_vs_ppo"] = paired(devs["greedy"], devs["ppo"]).as_dict()
    if "exact" in devs:
        table["ppo_vs_exact"] = paired(devs["ppo"], devs["exact"]).as_dict()
    return table


def main() -> None:
    """Train, evaluate and print one JSON line of results."""
    from demoshape.core.grid import target_counts
    from demoshape.planning import ppo_training
    from demoshape.planning.baselines import GreedyPlanner
    from demoshape.planning.evaluation import evaluate_planner
    from demoshape.planning.exact import ExactPlanner, solve
    from demoshape.planning.ppo import PPOPlanner
    from demoshape.planning.problem import CollectionProblem

    parser = argparse.ArgumentParser()
    parser.add_argument("grid")
    parser.add_argument("horizon", type=int)
    parser.add_argument("--episodes", type=int, default=ppo_training.DEFAULT_EPISODES)
    parser.add_argument("--episodes-eval", type=int, default=2000)
    parser.add_argument("--trials", type=int, default=30)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--no-exact", action="store_true")
    args = parser.parse_args()
    n1, n2 = (int(n) for n in args.grid.split("x"))
    counts = target_counts("uniform", (n1, n2), args.horizon)
    problem = CollectionProblem(tuple(int(c) for c in counts), 0.5, grid=(n1, n2))
    result: dict[str, Any] = {
        "grid": [n1, n2],
        "horizon": args.horizon,
        "date": f"{datetime.now(UTC):%Y-%m-%d %H:%M} UTC",
        "load_before": os.getloadavg()[0],
    }
    started = time.perf_counter()
    model = ppo_training.train_ppo(problem, episodes=args.episodes, seed=args.seed, progress=False)
    result["ppo_training_s"] = time.perf_counter() - started
    result["ppo_episodes"] = model.metadata["episodes_trained"]
    planners: dict[str, Any] = {"ppo": PPOPlanner(model), "greedy": GreedyPlanner(problem)}
    started = time.perf_counter()
    for name, planner in planners.items():
        mean, se = evaluate_planner(planner, problem, args.episodes_eval, seed=1)
        result[name] = {"mean": mean, "se": se}
    if not args.no_exact:
        solved = time.perf_counter()
        policy = solve(problem, "deviation")
        result["exact_solve_s"] = time.perf_counter() - solved
        result["exact_expected"] = policy.expected_deviation
        result["ppo_gap"] = result["ppo"]["mean"] / policy.expected_deviation
        planners["exact"] = ExactPlanner(policy)
    result["table"] = _table(planners, problem, args.trials, args.seed)
    result["evaluation_s"] = time.perf_counter() - started
    result["load_after"] = os.getloadavg()[0]
    print(json.dumps(result), flush=True)


if __name__ == "__main__":
    main()
