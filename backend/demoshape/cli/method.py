"""The method's commands: ``solve``, ``train-ppo`` and ``simulate`` (paper §III, §IV-A).

They share the collection problem's options (``--bins`` or ``--grid``, ``--horizon``,
``--sigma``, ``--target``, ``--target-counts``), which :func:`.problem_options.build_problem`
checks and turns into the MDP.
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Any

import typer

from demoshape.cli.problem_options import (
    BinsOption,
    CountsOption,
    GridOption,
    HorizonOption,
    SigmaOption,
    TargetOption,
    build_problem,
    parse_sigmas,
)
from demoshape.cli.shared import JsonOption, UsageError, emit, usage_errors
from demoshape.cli.simulate_grid import simulate_grid

PlotOption = Annotated[
    Path | None, typer.Option("--plot", help="Write the figures to this PNG file.")
]


def solve(
    bins: BinsOption = None,
    grid: GridOption = None,
    horizon: HorizonOption = None,
    sigma: SigmaOption = "0.5",
    target: TargetOption = None,
    target_counts: CountsOption = None,
    objective: Annotated[
        str, typer.Option("--objective", help="deviation (expected e_dev) or paper (eq. 5).")
    ] = "deviation",
    out: Annotated[Path | None, typer.Option("--out", help="Write the policy file here.")] = None,
    as_json: JsonOption = False,
) -> None:
    """Solve the optimal collection policy exactly by backward induction (intervals or a grid)."""
    from demoshape.planning.exact import Objective
    from demoshape.planning.exact import solve as solve_exact

    with usage_errors():
        if objective not in {o.value for o in Objective}:
            raise UsageError("--objective must be 'deviation' or 'paper'")
        problem = build_problem(bins, horizon, sigma, target, target_counts, grid=grid)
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
    bins: BinsOption = None,
    grid: GridOption = None,
    horizon: HorizonOption = None,
    sigma: SigmaOption = "0.5",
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
    """Simulated collection (paper §IV-A): natural vs active e_dev, and the sigma_d sweep.

    With ``--grid``: natural vs exact vs greedy over the grid's cells (no sweep, no figures).
    """
    from demoshape.analysis import figures, simulated_collection

    if grid is not None:
        unused = teacher_bias_sd != 0.0 or teacher_sigma_range is not None or plot is not None
        options = (bins, grid, horizon, sigma, target, target_counts)
        simulate_grid(planner, options, trials, seed, unused).emit(as_json)
        return
    with usage_errors():
        if trials < 1:
            raise UsageError("--trials must be at least 1")
        if planner is None:
            report, results, sweep = _paper_table(
                (bins, horizon, sigma, target, target_counts), trials, seed, _cache_dir()
            )
        else:
            problem = build_problem(bins, horizon, sigma, target, target_counts, default_bins=10)
            teachers = simulated_collection.TeacherPopulation(
                teacher_bias_sd, *_spread_range(teacher_sigma_range, problem.sigma)
            )
            report, trials_run = simulated_collection.run_planner(
                planner, problem, trials, seed, _cache_dir(), teachers
            )
    if plot is not None:
        if planner is None:
            figures.paper_figures(results, sweep, plot)
        else:
            figures.planner_figure(planner, problem, trials_run, plot)
        report["plot"] = str(plot)
    emit(report, as_json, _render_simulation)


def _cache_dir() -> Path:
    from demoshape.settings import Settings

    return Settings().cache_dir


def _paper_table(
    options: tuple[int | None, int | None, str, str | None, str | None],
    trials: int,
    seed: int,
    cache: Path,
) -> tuple[dict[str, Any], Any, Any]:
    """The paper's table and sweep (``simulate`` without ``--planner``), its options checked."""
    from demoshape.analysis import simulated_collection
    from demoshape.planning.states import reused_tables

    bins, horizon, sigma, target, target_counts = options
    n_bins = 10 if bins is None else bins
    if target is not None or target_counts is not None:
        raise UsageError("--target and --target-counts apply with --planner only")
    if n_bins < 1:
        raise UsageError("--bins must be at least 1")
    # The table's 15 solves are five sigmas for each of three targets: a target's shortfall
    # codes are built once.
    with reused_tables():
        return simulated_collection.paper_experiment(
            seed,
            trials,
            cache,
            n_bins=n_bins,
            horizon=2 * n_bins if horizon is None else horizon,
            sigma=parse_sigmas(sigma, 1)[0],
        )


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
    bins: BinsOption = None,
    grid: GridOption = None,
    horizon: HorizonOption = None,
    sigma: SigmaOption = "0.5",
    target: TargetOption = None,
    target_counts: CountsOption = None,
    episodes: Annotated[
        int | None, typer.Option("--episodes", help="Training budget (default: documented).")
    ] = None,
    seed: Annotated[int, typer.Option("--seed", help="Training seed.")] = 0,
    paper_settings: Annotated[
        bool,
        typer.Option(
            "--paper-settings",
            help="The paper's minibatch 64 and learning rate 3e-4, as before (README).",
        ),
    ] = False,
    as_json: JsonOption = False,
) -> None:
    """Train the PPO planner (stable-baselines3) and save it with its metadata."""
    from demoshape.planning import ppo_training

    with usage_errors():
        problem = build_problem(
            bins, horizon, sigma, target, target_counts, grid=grid, default_bins=10
        )
        settings, default_budget = (
            (ppo_training.PAPER_SETTINGS, ppo_training.PAPER_SETTINGS_EPISODES)
            if paper_settings
            else (ppo_training.PPOSettings(), ppo_training.DEFAULT_EPISODES)
        )
        budget = default_budget if episodes is None else episodes
        if budget < 1:
            raise UsageError("--episodes must be at least 1")
        model = ppo_training.train_ppo(
            problem, episodes=budget, seed=seed, progress=not as_json, settings=settings
        )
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
