"""Planners by name: ``natural``, ``greedy``, ``exact`` or ``ppo:FILE``."""

from __future__ import annotations

from pathlib import Path

from demoshape.planning.adaptive import AdaptivePlanner
from demoshape.planning.base import Planner
from demoshape.planning.baselines import GreedyPlanner, NaturalPlanner
from demoshape.planning.cache import load_or_solve
from demoshape.planning.exact import ExactPlanner, Objective
from demoshape.planning.problem import CollectionProblem

PLANNER_NAMES = ("natural", "greedy", "exact", "adaptive", "oracle", "ppo:FILE")


def make_planner(
    spec: str,
    problem: CollectionProblem,
    *,
    cache_dir: Path | None = None,
    objective: Objective | str = Objective.DEVIATION,
) -> Planner:
    """The planner that ``spec`` names, for ``problem``.

    ``exact`` loads the cached policy or solves it; ``adaptive`` learns the teacher as it goes;
    ``ppo:FILE`` loads a trained model, which must have been trained for ``problem``. The
    ``oracle`` exists only inside simulations, which know their teacher.
    """
    if spec == "natural":
        return NaturalPlanner()
    if spec == "greedy":
        return GreedyPlanner(problem)
    if spec == "exact":
        return ExactPlanner(load_or_solve(problem, objective, cache_dir))
    if spec == "adaptive":
        return AdaptivePlanner(problem, objective=objective)
    if spec == "oracle":
        raise ValueError("the oracle needs the simulated teacher's bias and spread")
    if spec.startswith("ppo:") and len(spec) > 4:
        from demoshape.planning.ppo import PPOPlanner

        planner = PPOPlanner.from_file(Path(spec[4:]))
        if planner.problem != problem:
            raise ValueError(
                f"the PPO model was trained for {planner.problem.describe()}, "
                f"not for {problem.describe()}"
            )
        return planner
    raise ValueError(f"unknown planner {spec!r}; expected one of {', '.join(PLANNER_NAMES)}")
