"""PPO against greedy (and the exact optimum where it is solvable) on a grid of two features.

Trains PPO (the documented default budget unless ``--episodes``) for the uniform target over the
grid, sigma_d = 0.5 per axis, then estimates each planner's expected e_dev by Monte Carlo with
common random numbers (``planning.evaluation``); the exact policy's value is exact.
Usage: PYTHONPATH=backend .venv/bin/python benchmarks/grid_planners.py 3x3 18 [--episodes E]
[--no-exact] [--episodes-eval M]
"""

from __future__ import annotations

import argparse
import json
import os
import time
from datetime import UTC, datetime


def main() -> None:
    """Train, evaluate and print one JSON line of results."""
    from demoshape.core.grid import target_counts
    from demoshape.planning import ppo_training
    from demoshape.planning.baselines import GreedyPlanner
    from demoshape.planning.evaluation import evaluate_planner
    from demoshape.planning.exact import solve
    from demoshape.planning.ppo import PPOPlanner
    from demoshape.planning.problem import CollectionProblem

    parser = argparse.ArgumentParser()
    parser.add_argument("grid")
    parser.add_argument("horizon", type=int)
    parser.add_argument("--episodes", type=int, default=ppo_training.DEFAULT_EPISODES)
    parser.add_argument("--episodes-eval", type=int, default=2000)
    parser.add_argument("--no-exact", action="store_true")
    args = parser.parse_args()
    n1, n2 = (int(n) for n in args.grid.split("x"))
    counts = target_counts("uniform", (n1, n2), args.horizon)
    problem = CollectionProblem(tuple(int(c) for c in counts), 0.5, grid=(n1, n2))
    result: dict[str, object] = {
        "grid": [n1, n2],
        "horizon": args.horizon,
        "date": f"{datetime.now(UTC):%Y-%m-%d %H:%M} UTC",
        "load_before": os.getloadavg()[0],
    }
    started = time.perf_counter()
    model = ppo_training.train_ppo(problem, episodes=args.episodes, seed=0, progress=False)
    result["ppo_training_s"] = time.perf_counter() - started
    result["ppo_episodes"] = model.metadata["episodes_trained"]
    for name, planner in (("ppo", PPOPlanner(model)), ("greedy", GreedyPlanner(problem))):
        mean, se = evaluate_planner(planner, problem, args.episodes_eval, seed=1)
        result[name] = {"mean": mean, "se": se}
    if not args.no_exact:
        result["exact_expected"] = solve(problem, "deviation").expected_deviation
    result["load_after"] = os.getloadavg()[0]
    print(json.dumps(result))


if __name__ == "__main__":
    main()
