"""Studies and their data: ``simulate-study``, ``import-paper-data``, ``analyze`` (§IV-B, §V-B).

``simulate-study`` drives a running server over HTTP; the others work on ``DATABASE_URL``
directly, and report the study domain's errors as usage errors (exit code 2).
"""

from __future__ import annotations

from enum import StrEnum
from pathlib import Path
from typing import Annotated, Any, TypeVar

import typer

from demoshape.cli.shared import (
    JsonOption,
    StudyOption,
    UsageError,
    emit,
    study_errors,
    usage_errors,
)

Choice = TypeVar("Choice", bound=StrEnum)


def _choice(option: str, value: str, kind: type[Choice]) -> Choice:
    """``value`` as a member of ``kind``, or a :class:`UsageError` naming ``option``."""
    names = [member.value for member in kind]
    if value not in names:
        raise UsageError(f"{option} must be one of {', '.join(names)}, not {value!r}")
    return kind(value)


def simulate_study(
    server: Annotated[str, typer.Option("--server", help="The study server's URL.")],
    participants: Annotated[
        int, typer.Option("--participants", help="Simulated participants K.")
    ] = 17,
    seed: Annotated[int, typer.Option("--seed", help="Seed of the simulated teachers.")] = 0,
    token: Annotated[
        str | None,
        typer.Option("--token", envvar="DEMOSHAPE_API_TOKEN", help="API token (Bearer)."),
    ] = None,
    study: Annotated[
        str | None,
        typer.Option("--study", help="Use this study (id or name) instead of a new one."),
    ] = None,
    robot: Annotated[
        str | None,
        typer.Option(
            "--robot",
            help="The simulated Pepper the server drives (tcp://HOST:PORT of `robot simulate`): "
            "each throw waits for it and is recorded on it.",
        ),
    ] = None,
    protocol: Annotated[
        str | None,
        typer.Option(
            "--protocol",
            help="The new study's preset: paper-ballthrow (default), paper-ballthrow-adaptive "
            "or paper-ballthrow-2d (two features).",
        ),
    ] = None,
    as_json: Annotated[bool, typer.Option("--json", help="Print JSON.")] = False,
) -> None:
    """Run K simulated participants through a running server and print the analysis table."""
    import httpx

    from demoshape.experiments.simulated_study import StudyRunError, run_simulated_study
    from demoshape.experiments.simulated_study_report import render_table
    from demoshape.sim.robot_hands import RobotHandsError
    from demoshape.study.protocol import PRESETS

    with usage_errors():
        if protocol is not None and study is not None:
            raise UsageError("--protocol makes a new study; --study names an existing one")
        preset = protocol or "paper-ballthrow"
        if preset not in PRESETS:
            raise UsageError(f"--protocol must be one of {', '.join(PRESETS)}, not {preset!r}")
        try:
            result = run_simulated_study(server, token, participants, seed, study, preset, robot)
        except (StudyRunError, RobotHandsError) as exc:
            raise UsageError(str(exc)) from None
        except httpx.TransportError as exc:
            raise UsageError(f"cannot reach {server}: {exc}") from None
    emit(result, as_json, render_table)


def import_paper_data(
    path: Annotated[Path, typer.Argument(help="The paper's data folder (or one task's).")],
    task: Annotated[str, typer.Option("--task", help="forward or backward.")] = "forward",
    study: Annotated[
        str | None,
        typer.Option("--study", help="The new study's name (default paper-ballthrow-TASK)."),
    ] = None,
    include_pilot: Annotated[
        bool, typer.Option("--include-pilot", help="Also import the pilot participants.")
    ] = False,
    as_json: JsonOption = False,
) -> None:
    """Import the paper's published demonstrations into a new study on ``DATABASE_URL``."""
    from demoshape.services.context import open_context
    from demoshape.services.paper_import import import_paper_data as run_import

    with usage_errors(), study_errors():
        if task not in ("forward", "backward"):
            raise UsageError("--task must be 'forward' or 'backward'")
        with open_context() as context:
            report = run_import(context, path, task, study, include_pilot)
    emit(
        report.as_dict(),
        as_json,
        lambda r: (
            f"imported {r['participants']} participants ({r['pilots']} pilots), "
            f"{r['demonstrations']} demonstrations of the {r['task']} task into study "
            f"{r['study_name']!r} (id {r['study_id']})"
        ),
    )


def _render_test(kind: str, test: dict[str, Any] | None) -> str:
    """``kind t(df) = t, p, d`` of a comparison's JSON (null statistics shown as n/a)."""
    if test is None:
        return "no test (fewer than two values per group)"

    def number(key: str, digits: int) -> str:
        return "n/a" if test[key] is None else f"{test[key]:.{digits}f}"

    p = test["p"]
    p_text = "p = n/a" if p is None else "p < .001" if p < 0.001 else f"p = {p:.3f}"
    return f"{kind} t({test['df']:g}) = {number('t', 2)}, {p_text}, d = {number('cohens_d', 2)}"


def _render_pilots(pilots: dict[str, Any]) -> list[str]:
    """The pilots' line: how many the study has and what the analysis did with them."""
    if "note" in pilots:
        return [f"pilots ({pilots['mode']}): {pilots['note']}"]
    if not pilots["in_study"]:
        return []
    done = {
        "exclude": "left out (--pilots separate or include analyses them)",
        "separate": "analysed on their own, without the main participants",
        "include": "pooled with the main participants",
    }[pilots["mode"]]
    return [f"pilots: {pilots['in_study']} in the study, {done}"]


def _render_analysis(result: dict[str, Any]) -> str:
    study = result["study"]
    lines = [f"Study {study['name']!r} (id {study['id']}), edge rule {result['edge_rule']}"]
    lines += _render_pilots(result["pilots"])
    for task, entry in result["tasks"].items():
        deviation = entry["deviation"]
        if deviation is None:
            lines.append(f"{task}: no complete block")
            continue
        cells = [
            f"{c} M = {s['mean']:.3f} (SD {s['sd']:.3f}, n = {s['n']})"
            for c, s in deviation["summaries"].items()
        ]
        lines.append(f"{task}: e_dev " + "; ".join(cells))
        lines.append("  " + _render_test("paired", deviation["comparison"]))
    for item in result["questionnaire"]:
        test = _render_test("independent", item["comparison"])
        lines.append(f"questionnaire {item['item']}: {test}")
    for task, sets in (result["bc"] or {}).items():
        for name, entry in sets.items():
            cells = [f"{c} {s['mean']:.3f} ({s['sd']:.3f})" for c, s in entry["summaries"].items()]
            lines.append(f"BC {task} {name}: e_dist " + ", ".join(cells))
            lines.append("  " + _render_test("paired", entry["comparison"]))
    lines += [f"report written to {path}" for path in result.get("report", [])]
    return "\n".join(lines)


def analyze(
    study: StudyOption,
    as_json: JsonOption = False,
    report: Annotated[
        Path | None, typer.Option("--report", help="Write Markdown reports with figures here.")
    ] = None,
    bc: Annotated[
        Path | None,
        typer.Option("--bc", help="Models folder with evaluation.json (default: the study's)."),
    ] = None,
    edge_rule: Annotated[
        str,
        typer.Option(
            "--edge-rule",
            help="A throw on an interval edge: robust (in the interval it opens) or truncate "
            "(the paper's floating-point arithmetic, for its printed backward table).",
        ),
    ] = "robust",
    pilots: Annotated[
        str,
        typer.Option(
            "--pilots",
            help="Pilot participants (imported with --include-pilot): exclude, separate "
            "(analysed on their own) or include (pooled with the others).",
        ),
    ] = "exclude",
) -> None:
    """The study's analysis (§V-B): e_dev, paired t-test, Cohen's d, questionnaire, BC."""
    from demoshape.analysis.study_analysis import PilotMode, analyse_study
    from demoshape.analysis.study_report import write_study_reports
    from demoshape.core.binning import EdgeRule
    from demoshape.services import bc_files
    from demoshape.services.analysis_records import read_study_data
    from demoshape.services.context import open_context
    from demoshape.services.studies import study_by_reference

    with usage_errors(), study_errors():
        rule = _choice("--edge-rule", edge_rule, EdgeRule)
        mode = _choice("--pilots", pilots, PilotMode)
    with usage_errors(), study_errors(), open_context() as context:
        info = study_by_reference(context, study)
        data = read_study_data(context, info.id, mode)
        models = bc or bc_files.default_models_dir(context.data_dir, info.id)
        errors = None
        if bc is not None or (models / bc_files.EVALUATION).is_file():
            errors = bc_files.read_evaluation(models, info.id, data.name)
        analysis = analyse_study(data, errors, rule)
        result = analysis.as_dict()
        if report is not None:
            result["report"] = [str(p) for p in write_study_reports(report, analysis)]
    emit(result, as_json, _render_analysis)
