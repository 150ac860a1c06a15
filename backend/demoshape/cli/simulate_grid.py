"""``simulate --grid``: the simulated experiment of §IV-A over the cells of two features.

Without ``--planner`` it prints natural vs exact vs greedy on the three grid targets with the
paper's statistics; with one, that planner's e_dev. The teacher population and the figures of
the 1-D command do not apply to a grid yet, so their options are refused with it.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from demoshape.cli.problem_options import build_problem
from demoshape.cli.shared import UsageError, emit, usage_errors

ProblemOptions = tuple[int | None, str, int | None, str, str | None, str | None]


@dataclass(frozen=True)
class GridSimulation:
    """The report of ``simulate --grid`` and how it is printed."""

    report: dict[str, Any]

    def emit(self, as_json: bool) -> None:
        """Print the report as JSON or as text."""
        render = _render_planner if "planner" in self.report else _render_table
        emit(self.report, as_json, render)


def simulate_grid(
    planner: str | None, options: ProblemOptions, trials: int, seed: int, unused: bool
) -> GridSimulation:
    """Run the grid experiment (or one planner) for the problem options of ``simulate``."""
    from demoshape.analysis import simulated_grid
    from demoshape.settings import Settings

    bins, grid, horizon, sigma, target, target_counts = options
    with usage_errors():
        if unused:
            raise UsageError(
                "--teacher-bias-sd, --teacher-sigma-range and --plot do not apply with --grid"
            )
        if trials < 1:
            raise UsageError("--trials must be at least 1")
        if planner is None and (target is not None or target_counts is not None):
            raise UsageError("--target and --target-counts apply with --planner only")
        problem = build_problem(bins, horizon, sigma, target, target_counts, grid=grid)
        cache = Settings().cache_dir
        if planner is not None:
            return GridSimulation(
                simulated_grid.run_grid_planner(planner, problem, trials, seed, cache)
            )
        assert problem.grid is not None
        sigmas = (problem.sigmas[0], problem.sigmas[1])
        return GridSimulation(
            simulated_grid.grid_experiment(
                seed, trials, cache, problem.grid, problem.horizon, sigmas
            )
        )


def _render_planner(report: dict[str, Any]) -> str:
    return (
        f"{report['planner']}: e_dev {report['deviation_mean']:.4f} "
        f"(SD {report['deviation_sd']:.4f}) over {report['trials']} trials"
    )


def _test(test: dict[str, Any]) -> str:
    t, p, d = (
        test[key] if test[key] is not None else float("nan") for key in ("t", "p", "cohens_d")
    )
    return f"{t:7.2f} {p:9.2e} {d:6.2f}"


def _render_table(report: dict[str, Any]) -> str:
    n1, n2 = report["grid"]
    lines = [
        f"Simulated collection on a {n1} x {n2} grid, T={report['horizon']}, "
        f"sigma_d={report['sigmas']}, {report['trials']} trials, seed {report['seed']}",
        "",
        f"{'target':<9} {'natural M (SD)':<17} {'exact M (SD)':<17} {'greedy M (SD)':<17} "
        f"{'exact E':>7}   {'nat-exact t':>7} {'p':>9} {'d':>6}   {'greedy-exact t':>7} "
        f"{'p':>9} {'d':>6}",
    ]
    for kind, row in report["targets"].items():
        cells = " ".join(
            f"{row[c]['mean']:.4f} ({row[c]['sd']:.4f}) " for c in ("natural", "exact", "greedy")
        )
        lines.append(
            f"{kind:<9} {cells} {row['exact_expected']:7.4f}   {_test(row['natural_vs_exact'])}"
            f"   {_test(row['greedy_vs_exact'])}"
        )
    lines += ["", "exact E: the exact policy's expected e_dev (eq. 6 over the cells)"]
    return "\n".join(lines)
