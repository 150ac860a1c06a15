"""The simulated-collection experiment of the paper (§IV-A, figures 3-5).

A seeded synthetic pool of 40 feature values stands for the demonstrations teachers give
naturally; natural collection subsamples T of them at random, active collection asks a planner
for an interval and draws the realised value from the teacher model (eq. 3-4). Positions are in
interval units (the paper's feature range [0, 10] with 10 intervals of length 1).

The paper does not publish its pool. Ours is imbalanced the same way its natural deviations
suggest: 60 % of the values near 15 % of the range, 40 % near 85 %, almost none in the middle.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from demoshape.analysis.stats import Comparison, Summary, paired, summarise
from demoshape.core import targets
from demoshape.core.reward import deviation
from demoshape.planning.adaptive import OraclePlanner
from demoshape.planning.base import Planner
from demoshape.planning.cache import load_or_solve
from demoshape.planning.collection_episodes import SimulatedTeacher, collect_active
from demoshape.planning.exact import ExactPlanner, Objective
from demoshape.planning.problem import CollectionProblem
from demoshape.planning.registry import make_planner

POOL_SIZE = 40
PAPER_BINS = 10
PAPER_HORIZON = 20
PAPER_SIGMA = 0.5
PAPER_TRIALS = 30
SENSITIVITY_SIGMAS = (0.1, 0.2, 0.5, 0.8, 1.0)
# The paper's active e_dev at sigma_d = 0.5 (§V-A), for comparison in the report.
PAPER_ACTIVE_DEVIATION = {"uniform": 0.085, "normal": 0.0875, "bimodal": 0.1075}
PAPER_NATURAL_DEVIATION = {"uniform": 0.345, "normal": 0.625, "bimodal": 0.452}


def synthetic_pool(n_bins: int, rng: np.random.Generator) -> NDArray[np.float64]:
    """40 imbalanced feature positions in [0, N] (see the module docstring)."""
    low_mode = rng.random(POOL_SIZE) < 0.6
    values = np.where(
        low_mode,
        rng.normal(0.15 * n_bins, 0.12 * n_bins, POOL_SIZE),
        rng.normal(0.85 * n_bins, 0.10 * n_bins, POOL_SIZE),
    )
    return np.clip(values, 0.0, float(n_bins))


def counts_of(positions: NDArray[np.float64], n_bins: int) -> NDArray[np.int64]:
    """Counts per interval of positions in [0, N] (the top edge in the last interval)."""
    idx = np.minimum(positions.astype(np.int64), n_bins - 1)
    return np.bincount(idx, minlength=n_bins).astype(np.int64)


@dataclass(frozen=True)
class Trials:
    """Positions collected in each trial and their e_dev (eq. 6)."""

    positions: list[NDArray[np.float64]]
    deviations: NDArray[np.float64]

    def summary(self) -> Summary:
        """Mean and population SD of e_dev over the trials."""
        return summarise(self.deviations)


def _trials(runs: list[NDArray[np.float64]], problem: CollectionProblem) -> Trials:
    devs = np.array([float(deviation(counts_of(p, problem.n_bins), problem.target)) for p in runs])
    return Trials(runs, devs)


def natural_trials(
    pool: NDArray[np.float64], problem: CollectionProblem, trials: int, rng: np.random.Generator
) -> Trials:
    """Each trial subsamples T pool values without replacement (natural collection)."""
    if problem.horizon > pool.size:
        raise ValueError(f"the pool holds {pool.size} values, fewer than T = {problem.horizon}")
    return _trials(
        [rng.choice(pool, problem.horizon, replace=False) for _ in range(trials)], problem
    )


def active_trials(
    planner: Planner, problem: CollectionProblem, trials: int, rng: np.random.Generator
) -> Trials:
    """Each trial runs one planner-guided episode against the teacher model."""
    return _trials([collect_active(planner, problem, rng) for _ in range(trials)], problem)


def _streams(seed: int, count: int) -> list[np.random.Generator]:
    return [np.random.default_rng(s) for s in np.random.SeedSequence(seed).spawn(count)]


@dataclass(frozen=True)
class TeacherPopulation:
    """Simulated teachers: bias ~ Normal(0, bias_sd^2), spread ~ Uniform(low, high).

    Both in interval units; the paper's model is bias_sd = 0 and low = high = sigma_d.
    """

    bias_sd: float
    spread_low: float
    spread_high: float

    def __post_init__(self) -> None:
        if not self.bias_sd >= 0:
            raise ValueError("the teacher bias sd must not be negative")
        if not 0 < self.spread_low <= self.spread_high:
            raise ValueError("the teacher spread range must be positive and LO <= HI")

    def draw(self, rng: np.random.Generator) -> SimulatedTeacher:
        """One teacher."""
        bias = float(rng.normal(0.0, self.bias_sd)) if self.bias_sd > 0 else 0.0
        return SimulatedTeacher(bias, float(rng.uniform(self.spread_low, self.spread_high)))


def run_planner(
    spec: str,
    problem: CollectionProblem,
    trials: int,
    seed: int,
    cache_dir: Path | None,
    teachers: TeacherPopulation | None = None,
) -> tuple[dict[str, Any], Trials]:
    """``simulate --planner``: e_dev of one planner over ``trials`` episodes.

    Each trial draws its teacher from ``teachers`` (default: the paper's fixed model) from a
    stream that depends on the seed alone, so runs of different planners with one seed meet the
    same teachers and can be compared trial by trial. ``oracle`` is solved for each teacher.
    """
    if trials < 1:
        raise ValueError("--trials must be at least 1")
    population = teachers or TeacherPopulation(0.0, problem.sigma, problem.sigma)
    pool_rng, teacher_rng, run_rng = _streams(seed, 3)
    drawn = [population.draw(teacher_rng) for _ in range(trials)]
    if spec == "oracle":
        runs = [
            collect_active(OraclePlanner(problem, t.bias, t.spread), problem, run_rng, t)
            for t in drawn
        ]
        checksum = "per-teacher"
    else:
        planner = make_planner(spec, problem, cache_dir=cache_dir)
        checksum = planner.checksum
        if planner.name == "natural":
            pool = synthetic_pool(problem.n_bins, pool_rng)
            runs = natural_trials(pool, problem, trials, run_rng).positions
        else:
            runs = [collect_active(planner, problem, run_rng, t) for t in drawn]
    result = _trials(runs, problem)
    summary = result.summary()
    report = {
        "planner": spec,
        "planner_checksum": checksum,
        "problem": problem.describe(),
        "teachers": asdict(population),
        "trials": trials,
        "seed": seed,
        "deviation_mean": summary.mean,
        "deviation_sd": summary.sd,
        "per_trial": result.deviations.tolist(),
        "per_trial_teacher": [asdict(t) for t in drawn],
    }
    return report, result


@dataclass(frozen=True)
class TargetResult:
    """Natural vs active collection for one target distribution."""

    kind: str
    problem: CollectionProblem
    natural: Trials
    active: Trials
    comparison: Comparison


def paper_experiment(
    seed: int,
    trials: int,
    cache_dir: Path | None,
    *,
    n_bins: int = PAPER_BINS,
    horizon: int = PAPER_HORIZON,
    sigma: float = PAPER_SIGMA,
) -> tuple[dict[str, Any], list[TargetResult], dict[str, dict[float, Summary]]]:
    """The whole §IV-A experiment: the table of figure 3 and the sweep of figure 5.

    Active collection uses the exact policy (objective ``deviation``) solved for each sigma_d;
    the report gives, beside the trials' mean, that policy's exact expected e_dev. The
    defaults are the paper's: N = 10, T = 20, the table at sigma_d = 0.5.
    """
    if trials < 2:
        raise ValueError("--trials must be at least 2 for the paired t-test")
    pool_rng, *natural_rngs = _streams(seed, 1 + len(targets.TARGET_KINDS))
    pool = synthetic_pool(n_bins, pool_rng)
    results: list[TargetResult] = []
    sweep: dict[str, dict[float, Summary]] = {}
    expected: dict[str, dict[float, float]] = {}
    for i, kind in enumerate(targets.TARGET_KINDS):
        counts = targets.largest_remainder(targets.named(kind, n_bins), horizon)
        natural = natural_trials(
            pool,
            CollectionProblem(tuple(int(c) for c in counts), PAPER_SIGMA),
            trials,
            natural_rngs[i],
        )
        sweep[kind] = {}
        expected[kind] = {}
        for j, sweep_sigma in enumerate(sorted({*SENSITIVITY_SIGMAS, sigma})):
            problem = CollectionProblem(tuple(int(c) for c in counts), sweep_sigma)
            policy = load_or_solve(problem, Objective.DEVIATION, cache_dir)
            expected[kind][sweep_sigma] = policy.expected_deviation
            planner = ExactPlanner(policy)
            stream = np.random.default_rng(np.random.SeedSequence([seed, i, j]))
            active = active_trials(planner, problem, trials, stream)
            sweep[kind][sweep_sigma] = active.summary()
            if sweep_sigma == sigma:
                results.append(
                    TargetResult(
                        kind,
                        problem,
                        natural,
                        active,
                        paired(natural.deviations, active.deviations),
                    )
                )
    report = _report(seed, trials, (n_bins, horizon, sigma), pool, results, sweep, expected)
    return report, results, sweep


def _report(
    seed: int,
    trials: int,
    shape: tuple[int, int, float],
    pool: NDArray[np.float64],
    results: list[TargetResult],
    sweep: dict[str, dict[float, Summary]],
    expected: dict[str, dict[float, float]],
) -> dict[str, Any]:
    """The experiment's JSON report: the table beside the paper's numbers, and the sweep."""
    n_bins, horizon, sigma = shape
    return {
        "seed": seed,
        "trials": trials,
        "bins": n_bins,
        "horizon": horizon,
        "sigma": sigma,
        "pool": pool.tolist(),
        "targets": {
            r.kind: {
                "target_counts": list(r.problem.target_counts),
                "natural": r.natural.summary().as_dict(),
                "active": r.active.summary().as_dict(),
                "active_expected": expected[r.kind][sigma],
                "test": r.comparison.as_dict(),
                "paper": {
                    "natural_mean": PAPER_NATURAL_DEVIATION[r.kind],
                    "active_mean": PAPER_ACTIVE_DEVIATION[r.kind],
                },
            }
            for r in results
        },
        "sensitivity": {
            kind: [
                {"sigma": s, **summary.as_dict(), "expected": expected[kind][s]}
                for s, summary in by_sigma.items()
            ]
            for kind, by_sigma in sweep.items()
        },
    }
