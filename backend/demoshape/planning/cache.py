"""Solved exact policies cached on disk, so that no request and no rerun solves twice."""

from __future__ import annotations

from pathlib import Path

from demoshape.planning.exact import Objective, SolvedPolicy, solve
from demoshape.planning.files import file_lock
from demoshape.planning.problem import CollectionProblem


def policy_path(cache_dir: Path, problem: CollectionProblem, objective: Objective | str) -> Path:
    """Where the policy of ``problem`` and ``objective`` lives in ``cache_dir``."""
    return cache_dir / f"exact-{problem.key()}-{Objective(objective).value}.npz"


def load_or_solve(
    problem: CollectionProblem, objective: Objective | str, cache_dir: Path | None
) -> SolvedPolicy:
    """The cached policy if a valid one is on disk, else a fresh solve (then cached); a solve
    of the same file elsewhere (the server's, another command's) is waited for, not repeated."""
    if cache_dir is None:
        return solve(problem, objective)
    path = policy_path(cache_dir, problem, objective)
    cached = valid_policy(path, problem, objective)
    if cached is not None:
        return cached
    with file_lock(path):
        cached = valid_policy(path, problem, objective)
        if cached is not None:
            return cached
        policy = solve(problem, objective)
        policy.save(path)
    return policy


def valid_policy(
    path: Path, problem: CollectionProblem, objective: Objective | str
) -> SolvedPolicy | None:
    """The policy file at ``path`` when it is a valid one of ``problem`` and ``objective``."""
    if not path.is_file():
        return None
    try:
        policy = SolvedPolicy.load(path)
    except ValueError:
        return None
    if policy.problem != problem or policy.objective != Objective(objective):
        return None
    return policy
