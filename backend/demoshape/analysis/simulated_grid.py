"""The simulated-collection experiment (paper §IV-A) on a grid of two features.

As in 1-D (``simulated_collection``), natural collection subsamples T of a seeded pool of 40
demonstrations and active collection asks a planner for a cell, the teacher landing by the
2-D model (each axis' eq. 3-4, ``core.grid``). The pool is a stated model, not data: its first
feature is the 1-D pool's imbalance (60 % near 15 % of the range, 40 % near 85 %), its second
piles up on one side (Normal at 30 % of the range, sd 15 %), independently of the first. The
price: how teachers' two errors correlate in reality is not modelled, in the pool or the teacher.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from demoshape.analysis.simulated_collection import POOL_SIZE, synthetic_pool
from demoshape.analysis.stats import paired, summarise
from demoshape.core import grid as grids
from demoshape.core import targets
from demoshape.core.reward import deviation
from demoshape.planning.base import Planner
from demoshape.planning.baselines import GreedyPlanner
from demoshape.planning.cache import load_or_solve
from demoshape.planning.exact import ExactPlanner, Objective
from demoshape.planning.problem import CollectionProblem
from demoshape.planning.registry import make_planner


def grid_pool(shape: grids.Shape, rng: np.random.Generator) -> NDArray[np.float64]:
    """40 imbalanced positions (interval units per axis), shape (40, 2); see the module text."""
    n1, n2 = grids.check_shape(shape)
    first = synthetic_pool(n1, rng)
    second = np.clip(rng.normal(0.3 * n2, 0.15 * n2, POOL_SIZE), 0.0, float(n2))
    return np.column_stack([first, second])


def cells_of(positions: NDArray[np.float64], shape: grids.Shape) -> NDArray[np.int64]:
    """The cell of each position (the top edge of an axis in its last interval)."""
    n1, n2 = shape
    i1 = np.minimum(positions[:, 0].astype(np.int64), n1 - 1)
    i2 = np.minimum(positions[:, 1].astype(np.int64), n2 - 1)
    return grids.cell_of(i1, i2, shape)


def _shape(problem: CollectionProblem) -> grids.Shape:
    if problem.grid is None:
        raise ValueError("the grid experiment needs a problem over a grid")
    return problem.grid


def natural_deviations(
    pool: NDArray[np.float64], problem: CollectionProblem, trials: int, rng: np.random.Generator
) -> NDArray[np.float64]:
    """e_dev (eq. 6 over cells) of each trial subsampling T pool positions without replacement."""
    if problem.horizon > len(pool):
        raise ValueError(f"the pool holds {len(pool)} values, fewer than T = {problem.horizon}")
    shape = _shape(problem)
    out = []
    for _ in range(trials):
        chosen = pool[rng.choice(len(pool), problem.horizon, replace=False)]
        counts = np.bincount(cells_of(chosen, shape), minlength=problem.n_bins)
        out.append(float(deviation(counts, problem.target)))
    return np.array(out)


def active_deviations(
    planner: Planner, problem: CollectionProblem, trials: int, rng: np.random.Generator
) -> NDArray[np.float64]:
    """e_dev of each planner-guided episode: aim at the asked cell's centre, land by the model."""
    shape = _shape(problem)
    n2 = shape[1]
    out = []
    for _ in range(trials):
        counts = np.zeros(problem.n_bins, dtype=np.int64)
        for _ in range(problem.horizon):
            cell = planner.next_interval(counts.copy())
            if cell is None:
                raise ValueError(f"planner {planner.name!r} gives no guidance to collect actively")
            aim = (cell // n2 + 0.5, cell % n2 + 0.5)
            position = np.array([grids.sample_grid_position(aim, shape, problem.sigmas, rng)])
            counts[int(cells_of(position, shape)[0])] += 1
        out.append(float(deviation(counts, problem.target)))
    return np.array(out)


def _streams(seed: int, count: int) -> list[np.random.Generator]:
    return [np.random.default_rng(s) for s in np.random.SeedSequence(seed).spawn(count)]


def run_grid_planner(
    spec: str, problem: CollectionProblem, trials: int, seed: int, cache_dir: Path | None
) -> dict[str, Any]:
    """``simulate --grid --planner``: e_dev of one planner over ``trials`` episodes."""
    if trials < 1:
        raise ValueError("--trials must be at least 1")
    pool_rng, run_rng = _streams(seed, 2)
    planner = make_planner(spec, problem, cache_dir=cache_dir)
    if planner.name == "natural":
        devs = natural_deviations(grid_pool(_shape(problem), pool_rng), problem, trials, run_rng)
    else:
        devs = active_deviations(planner, problem, trials, run_rng)
    summary = summarise(devs)
    return {
        "planner": spec,
        "planner_checksum": planner.checksum,
        "problem": problem.describe(),
        "trials": trials,
        "seed": seed,
        "deviation_mean": summary.mean,
        "deviation_sd": summary.sd,
        "per_trial": devs.tolist(),
    }


def grid_experiment(
    seed: int,
    trials: int,
    cache_dir: Path | None,
    shape: grids.Shape,
    horizon: int,
    sigmas: tuple[float, float],
) -> dict[str, Any]:
    """Natural vs exact vs greedy on the uniform, normal and bimodal grid targets (§IV-A, 2-D).

    Per target: each condition's mean and population SD of e_dev over ``trials`` trials, the
    paired t-tests natural vs exact and greedy vs exact with Cohen's d, and the exact policy's
    expected e_dev. The planners meet the same teacher draws (one stream per target).
    """
    if trials < 2:
        raise ValueError("--trials must be at least 2 for the paired t-test")
    pool_rng, *rngs = _streams(seed, 1 + len(targets.TARGET_KINDS))
    pool = grid_pool(shape, pool_rng)
    rows: dict[str, Any] = {}
    for i, kind in enumerate(targets.TARGET_KINDS):
        counts = grids.target_counts(kind, shape, horizon)
        problem = CollectionProblem(
            tuple(int(c) for c in counts), sigmas[0], grid=shape, second_sigma=sigmas[1]
        )
        natural = natural_deviations(pool, problem, trials, rngs[i])
        policy = load_or_solve(problem, Objective.DEVIATION, cache_dir)
        planners: dict[str, Planner] = {
            "exact": ExactPlanner(policy),
            "greedy": GreedyPlanner(problem),
        }
        active = {
            name: active_deviations(
                planner, problem, trials, np.random.default_rng(np.random.SeedSequence([seed, i]))
            )
            for name, planner in planners.items()
        }
        rows[kind] = {
            "target_counts": list(problem.target_counts),
            "natural": summarise(natural).as_dict(),
            **{name: summarise(devs).as_dict() for name, devs in active.items()},
            "natural_vs_exact": paired(natural, active["exact"]).as_dict(),
            "greedy_vs_exact": paired(active["greedy"], active["exact"]).as_dict(),
            "exact_expected": policy.expected_deviation,
        }
    return {
        "seed": seed,
        "trials": trials,
        "grid": list(shape),
        "horizon": horizon,
        "sigmas": list(sigmas),
        "pool": pool.tolist(),
        "targets": rows,
    }
