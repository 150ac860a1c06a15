"""Experiments in simulation where the truth is known: ``experiment bc`` (the paper's Q2)."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any

import typer

from demoshape.cli.shared import JsonOption, UsageError, emit, usage_errors

if TYPE_CHECKING:
    from demoshape.sim.population import Population


def experiment_bc(
    task: Annotated[str, typer.Option("--task", help="forward or backward.")] = "forward",
    seeds: Annotated[int, typer.Option("--seeds", help="How many seeds (0, 1, ...).")] = 5,
    teachers: Annotated[
        int, typer.Option("--teachers", help="Simulated teachers per seed (paper: 17).")
    ] = 17,
    epochs: Annotated[int, typer.Option("--epochs", help="BC training epochs (paper: 300).")] = 300,
    workers: Annotated[
        int, typer.Option("--workers", help="2: train the two conditions in two processes.")
    ] = 1,
    paper_data: Annotated[
        Path | None,
        typer.Option(
            "--paper-data",
            help="Fit the teachers to the paper's data here (the folder of forward/ and "
            "backward/); default: the fit stored with the program.",
        ),
    ] = None,
    plot: Annotated[Path | None, typer.Option("--plot", help="Write the figure (PNG).")] = None,
    report: Annotated[
        Path | None, typer.Option("--report", help="Write report.md (and the figure) here.")
    ] = None,
    as_json: JsonOption = False,
) -> None:
    """BC natural vs active with simulated teachers fitted to the paper's natural landings.

    Per seed, the teachers walk the study's sessions (natural and active blocks of 12 throws,
    the study's planner guiding), BC is trained per condition and each policy is thrown in the
    simulator on the paper's two test sets: e_dist, paired t-test, d_z and d_av.
    """
    from demoshape.analysis.bc_experiment_figure import bc_experiment_figure
    from demoshape.analysis.bc_experiment_stats import table_lines
    from demoshape.experiments.bc_experiment import ExperimentSettings, run_experiment

    with usage_errors():
        if seeds < 1:
            raise UsageError("--seeds must be at least 1")
        settings = ExperimentSettings(
            task=task,
            seeds=tuple(range(seeds)),
            teachers=teachers,
            epochs=epochs,
            workers=workers,
        )
        population = _population(task, paper_data)
    progress = None if as_json else (lambda line: typer.echo(line, err=True))
    result = run_experiment(population, settings, progress)
    if report is not None:
        result |= _write_report(result, report)
    if plot is not None:
        result["plot"] = str(bc_experiment_figure(result, plot))
    emit(result, as_json, lambda r: "\n".join(table_lines(r)))


def _population(task: str, paper_data: Path | None) -> Population:
    """The stored fit of ``task``'s teachers, or the fit of the paper's data at ``paper_data``."""
    from demoshape.analysis.paper_data import PaperDataError
    from demoshape.experiments.bc_experiment import paper_population
    from demoshape.sim.population import PAPER_POPULATIONS

    if paper_data is None:
        return PAPER_POPULATIONS[task]
    try:
        return paper_population(paper_data, task)
    except PaperDataError as exc:
        raise UsageError(f"--paper-data: {exc}") from exc


def _write_report(result: dict[str, Any], folder: Path) -> dict[str, str]:
    """``report.md`` and its figure ``e_dist.png`` in ``folder``; their paths."""
    from demoshape.analysis.bc_experiment_figure import bc_experiment_figure
    from demoshape.analysis.bc_experiment_stats import render_report

    folder.mkdir(parents=True, exist_ok=True)
    figure = bc_experiment_figure(result, folder / "e_dist.png")
    text = render_report(result) + f"\n![e_dist per seed]({figure.name})\n"
    (folder / "report.md").write_text(text, encoding="utf-8")
    return {"report": str(folder / "report.md"), "figure": str(figure)}
