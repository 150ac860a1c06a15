"""The method's commands: ``solve``, ``train-ppo`` and ``simulate`` (paper §III, §IV-A).

They share the collection problem's options (``--bins``, ``--horizon``, ``--sigma``,
``--target``, ``--target-counts``), which :func:`build_problem` checks and turns into the MDP.
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Any

import typer

from demoshape.cli.shared import JsonOption, UsageError, emit, usage_errors
from demoshape.core import targets
from demoshape.planning.problem import CollectionProblem

BinsOption = Annotated[int, typer.Option("--bins", help="Number of intervals N.")]
HorizonOption = Annotated[
    int | None,
    typer.Option(
        "--horizon", help="Demonstrations per episode T (default: the counts' sum, else 2N)."
    ),
]
SigmaOption = Annotated[float, typer.Option("--sigma", help="Transition sd sigma_d (eq. 4).")]
TargetOption = Annotated[
    str | None, typer.Option("--target", help="uniform, normal or bimodal (default uniform).")
]
CountsOption = Annotated[
    str | None, typer.Option("--target-counts", help="Comma-separated target counts c1,..,cN.")
]
PlotOption = Annotated[
    Path | None, typer.Option("--plot", help="Write the figures to this PNG file.")
]


def build_problem(
    bins: int, horizon: int | None, sigma: float, target: str | None, target_counts: str | None
) -> CollectionProblem:
    """The MDP parameters from the shared CLI options (a bad one raises :class:`UsageError`)."""
    if bins < 1:
        raise UsageError("--bins must be at least 1")
    if not sigma > 0:
        raise UsageError("--sigma must be positive")
    if target is not None and target_counts is not None:
        raise UsageError("give either --target or --target-counts, not both")
    if target_counts is not None:
        try:
            values = [float(part) for part in target_counts.split(",")]
        except ValueError:
            raise UsageError("--target-counts must be comma-separated whole numbers") from None
        counts = targets.validated_counts(values, bins)
        if horizon is not None and int(counts.sum()) != horizon:
            raise UsageError(
                f"--target-counts sum to {int(counts.sum())}, but --horizon is {horizon}"
            )
        return CollectionProblem(tuple(int(c) for c in counts), sigma)
    horizon = 2 * bins if horizon is None else horizon
    if horizon < 1:
        raise UsageError("--horizon must be at least 1")
    probabilities = targets.named(target or "uniform", bins)
    counts = targets.largest_remainder(probabilities, horizon)
    return CollectionProblem(tuple(int(c) for c in counts), sigma)


def solve(
    bins: BinsOption = 6,
    horizon: HorizonOption = None,
    sigma: SigmaOption = 0.5,
    target: TargetOption = None,
    target_counts: CountsOption = None,
    objective: Annotated[
        str, typer.Option("--objective", help="deviation (expected e_dev) or paper (eq. 5).")
    ] = "deviation",
    out: Annotated[Path | None, typer.Option("--out", help="Write the policy file here.")] = None,
    as_json: JsonOption = False,
) -> None:
    """Solve the optimal collection policy exactly by backward induction."""
    from demoshape.planning.exact import Objective
    from demoshape.planning.exact import solve as solve_exact

    with usage_errors():
        if objective not in {o.value for o in Objective}:
            raise UsageError("--objective must be 'deviation' or 'paper'")
        problem = build_problem(bins, horizon, sigma, target, target_counts)
        policy = solve_exact(problem, objective)
    result: dict[str, Any] = {
        "problem": problem.describe(),
        "objective": policy.objective.value,
        "expected_deviation": policy.expected_deviation,
        "expected_return": policy.expected_return,
        "states": policy.states,
        "seconds": policy.seconds,
    }
    if out is not None:
        result["checksum"] = policy.save(out)
        result["file"] = str(out)
    emit(
        result,
        as_json,
        lambda r: (
            f"solved {r['states']} states in {r['seconds']:.2f} s: expected e_dev "
            f"{r['expected_deviation']:.6f}, expected return {r['expected_return']:.6f}"
            + (f"\npolicy written to {r['file']}" if "file" in r else "")
        ),
    )


def simulate(
    planner: Annotated[
        str | None,
        typer.Option(
            "--planner", help="natural, greedy, exact or ppo:FILE (default: the paper table)."
        ),
    ] = None,
    bins: BinsOption = 10,
    horizon: HorizonOption = None,
    sigma: SigmaOption = 0.5,
    target: TargetOption = None,
    target_counts: CountsOption = None,
    trials: Annotated[int, typer.Option("--trials", help="Independent trials.")] = 30,
    seed: Annotated[int, typer.Option("--seed", help="Seed of the pool and the draws.")] = 0,
    teacher_bias_sd: Annotated[
        float, typer.Option("--teacher-bias-sd", help="Teacher bias ~ Normal(0, B^2).")
    ] = 0.0,
    teacher_sigma_range: Annotated[
        str | None,
        typer.Option(
            "--teacher-sigma-range", help="Teacher spread ~ Uniform(LO,HI); default sigma."
        ),
    ] = None,
    as_json: JsonOption = False,
    plot: PlotOption = None,
) -> None:
    """Simulated collection (paper §IV-A): natural vs active e_dev, and the sigma_d sweep."""
    from demoshape.analysis import figures, simulated_collection
    from demoshape.settings import Settings

    cache = Settings().cache_dir
    with usage_errors():
        if trials < 1:
            raise UsageError("--trials must be at least 1")
        if planner is None:
            _check_paper_table(bins, sigma, target, target_counts)
            report, results, sweep = simulated_collection.paper_experiment(
                seed,
                trials,
                cache,
                n_bins=bins,
                horizon=2 * bins if horizon is None else horizon,
                sigma=sigma,
            )
        else:
            problem = build_problem(bins, horizon, sigma, target, target_counts)
            teachers = simulated_collection.TeacherPopulation(
                teacher_bias_sd, *_spread_range(teacher_sigma_range, sigma)
            )
            report, trials_run = simulated_collection.run_planner(
                planner, problem, trials, seed, cache, teachers
            )
    if plot is not None:
        if planner is None:
            figures.paper_figures(results, sweep, plot)
        else:
            figures.planner_figure(planner, problem, trials_run, plot)
        report["plot"] = str(plot)
    emit(report, as_json, _render_simulation)


def _check_paper_table(
    bins: int, sigma: float, target: str | None, target_counts: str | None
) -> None:
    if target is not None or target_counts is not None:
        raise UsageError("--target and --target-counts apply with --planner only")
    if bins < 1:
        raise UsageError("--bins must be at least 1")
    if not sigma > 0:
        raise UsageError("--sigma must be positive")


def _spread_range(text: str | None, sigma: float) -> tuple[float, float]:
    if text is None:
        return sigma, sigma
    try:
        low, high = (float(part) for part in text.split(","))
    except ValueError:
        raise UsageError("--teacher-sigma-range must be two numbers LO,HI") from None
    return low, high


def _render_simulation(report: dict[str, Any]) -> str:
    if "planner" in report:
        return (
            f"{report['planner']}: e_dev {report['deviation_mean']:.4f} "
            f"(SD {report['deviation_sd']:.4f}) over {report['trials']} trials"
        )
    lines = [
        f"Simulated collection, N={report['bins']}, T={report['horizon']}, "
        f"sigma_d={report['sigma']}, {report['trials']} trials, seed {report['seed']}",
        "",
        f"{'target':<9} {'natural M (SD)':<17} {'active M (SD)':<17} {'t':>7} {'df':>4} "
        f"{'p':>9} {'d':>6}  {'exact E':>7}   paper natural / active",
    ]
    for kind, row in report["targets"].items():
        nat, act, test = row["natural"], row["active"], row["test"]
        t, p, d = (
            test[key] if test[key] is not None else float("nan") for key in ("t", "p", "cohens_d")
        )
        lines.append(
            f"{kind:<9} {nat['mean']:.4f} ({nat['sd']:.4f})  {act['mean']:.4f} ({act['sd']:.4f})  "
            f"{t:7.2f} {test['df']:4.0f} {p:9.2e} {d:6.2f}  {row['active_expected']:7.4f}   "
            f"{row['paper']['natural_mean']:.4f} / {row['paper']['active_mean']:.4f}"
        )
    lines += [
        "",
        "exact E: the exact policy's expected e_dev (eq. 6), of which the trials' mean is a sample",
        "",
        "Sensitivity: active e_dev M (SD) [exact E] by sigma_d",
    ]
    sigmas = [entry["sigma"] for entry in next(iter(report["sensitivity"].values()))]
    lines.append(f"{'target':<9} " + " ".join(f"{s:>24}" for s in sigmas))
    for kind, entries in report["sensitivity"].items():
        cells = (f"{e['mean']:.4f} ({e['sd']:.4f}) [{e['expected']:.4f}]" for e in entries)
        lines.append(f"{kind:<9} " + " ".join(cells))
    if "plot" in report:
        lines += ["", f"figures written to {report['plot']}"]
    return "\n".join(lines)


def train_ppo(
    out: Annotated[Path, typer.Option("--out", help="Write the model file here.")],
    bins: BinsOption = 10,
    horizon: HorizonOption = None,
    sigma: SigmaOption = 0.5,
    target: TargetOption = None,
    target_counts: CountsOption = None,
    episodes: Annotated[
        int | None, typer.Option("--episodes", help="Training budget (default: documented).")
    ] = None,
    seed: Annotated[int, typer.Option("--seed", help="Training seed.")] = 0,
    as_json: JsonOption = False,
) -> None:
    """Train the PPO planner (stable-baselines3) and save it with its metadata."""
    from demoshape.planning import ppo_training

    with usage_errors():
        problem = build_problem(bins, horizon, sigma, target, target_counts)
        budget = ppo_training.DEFAULT_EPISODES if episodes is None else episodes
        if budget < 1:
            raise UsageError("--episodes must be at least 1")
        model = ppo_training.train_ppo(problem, episodes=budget, seed=seed, progress=not as_json)
    checksum = model.save(out)
    result = {
        "file": str(out),
        "checksum": checksum,
        "problem": problem.describe(),
        "episodes": budget,
        "seed": seed,
        "seconds": model.metadata["training_seconds"],
    }
    emit(
        result,
        as_json,
        lambda r: (
            f"trained {r['episodes']} episodes in {r['seconds']:.1f} s; "
            f"model written to {r['file']}"
        ),
    )
