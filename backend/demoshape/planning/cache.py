"""Solved exact policies cached on disk, so that no request and no rerun solves twice."""

from __future__ import annotations

from pathlib import Path

from demoshape.planning.exact import Objective, SolvedPolicy, solve
from demoshape.planning.problem import CollectionProblem


def policy_path(cache_dir: Path, problem: CollectionProblem, objective: Objective | str) -> Path:
    """Where the policy of ``problem`` and ``objective`` lives in ``cache_dir``."""
    return cache_dir / f"exact-{problem.key()}-{Objective(objective).value}.npz"


def load_or_solve(
    problem: CollectionProblem, objective: Objective | str, cache_dir: Path | None
) -> SolvedPolicy:
    """The cached policy if a valid one is on disk, else a fresh solve (then cached)."""
    if cache_dir is None:
        return solve(problem, objective)
    path = policy_path(cache_dir, problem, objective)
    if path.exists():
        try:
            policy = SolvedPolicy.load(path)
        except ValueError:
            policy = None
        if policy is not None and policy.problem == problem:
            return policy
    policy = solve(problem, objective)
    policy.save(path)
    return policy
