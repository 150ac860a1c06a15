"""BC commands on a stored study (§V-B): ``train-bc``, ``evaluate-bc``, ``replay-paper-data``."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Any

import typer

from demoshape.cli.shared import (
    JsonOption,
    StudyOption,
    UsageError,
    emit,
    study_errors,
    usage_errors,
)


def train_bc(
    study: StudyOption,
    condition: Annotated[
        str | None, typer.Option("--condition", help="natural or active (default both).")
    ] = None,
    out: Annotated[
        Path | None, typer.Option("--out", help="Models folder (default DATA_DIR/bc/study-ID).")
    ] = None,
    epochs: Annotated[int, typer.Option("--epochs", help="Training epochs (paper: 300).")] = 300,
    seed: Annotated[int, typer.Option("--seed", help="Training seed.")] = 0,
    as_json: JsonOption = False,
) -> None:
    """Train the paper's BC policy per task and condition on the study's demonstrations."""
    from demoshape.experiments import bc_training
    from demoshape.learning.bc import BCConfig
    from demoshape.services import bc_files
    from demoshape.services.context import open_context
    from demoshape.services.exports import read_study
    from demoshape.services.studies import study_by_reference

    with usage_errors(), study_errors(), open_context() as context:
        if condition not in (None, "natural", "active"):
            raise UsageError("--condition must be 'natural' or 'active'")
        if epochs < 1:
            raise UsageError("--epochs must be at least 1")
        records = read_study(context, study_by_reference(context, study).id)
        conditions = [condition] if condition else ["natural", "active"]
        config = BCConfig(epochs=epochs, seed=seed)
        policies = bc_training.train_study(records, conditions, config, progress=not as_json)
        folder = out or bc_files.default_models_dir(context.data_dir, records.study_id)
        manifest = bc_training.save_models(folder, records, policies) | {"folder": str(folder)}
    emit(
        manifest,
        as_json,
        lambda m: "\n".join(
            [
                f"{e['task']} {e['condition']}: {e['transitions']} pairs, loss "
                f"{e['first_loss']:.4f} -> {e['final_loss']:.4f} in {e['epochs']} epochs, "
                f"{e['file']}"
                for e in m["models"]
            ]
            + [f"models written to {m['folder']}"]
        ),
    )


def _fidelity_line(task: str, fidelity: dict[str, Any]) -> str:
    f = fidelity["cross_validated"]
    return (
        f"{task} simulator replays the paper's {f['throws']} recorded throws with r = "
        f"{f['correlation']:.2f}, MAE {f['mae_m']:.3f} m (cross-validated by participant)"
    )


def _render_evaluation(result: dict[str, Any], written: Path) -> str:
    lines = [
        f"{task} {s['name']}: "
        + ", ".join(
            f"{c} e_dist {v['mean']:.3f} (SD {v['sd']:.3f})" for c, v in s["summaries"].items()
        )
        for task, sets in result["tasks"].items()
        for s in sets
    ]
    lines += [_fidelity_line(t, f) for t, f in result["replay_fidelity"].items()]
    lines.append("the simulator is a model fitted to the recordings, not the robot: see README")
    return "\n".join([*lines, f"results written to {written}"])


def evaluate_bc(
    study: StudyOption,
    models: Annotated[
        Path | None,
        typer.Option("--models", help="The folder train-bc wrote (default DATA_DIR/bc/study-ID)."),
    ] = None,
    robot: Annotated[
        str | None,
        typer.Option("--robot", help="Play the policies on this robot (tcp://HOST:9559 ...)."),
    ] = None,
    targets: Annotated[
        str | None,
        typer.Option("--targets", help="With --robot: overall, unseen or a file of distances."),
    ] = None,
    seed: Annotated[
        int | None, typer.Option("--seed", help="With --robot: the trial order's seed.")
    ] = None,
    as_json: JsonOption = False,
) -> None:
    """Roll the study's BC policies out in the simulated Pepper on the paper's test sets, or,
    with ``--robot``, play them on the robot while the experimenter types each landing.

    In the simulator each task's policies are thrown in that task's calibrated simulator; the
    result carries how faithfully that simulator replays the paper's recordings. A task the
    simulator is not calibrated for is refused. On the robot the evaluation is stored and an
    interrupted one resumes with the same command (:mod:`demoshape.cli.robot_evaluation`).
    """
    from demoshape.experiments import bc_training
    from demoshape.services import bc_files
    from demoshape.services.context import open_context
    from demoshape.services.studies import study_by_reference

    if robot is not None:
        from demoshape.cli.robot_evaluation import evaluate_on_robot

        evaluate_on_robot(study, models, robot, targets or "overall", seed, as_json)
        return
    with usage_errors():
        if targets is not None or seed is not None:
            raise UsageError("--targets and --seed go with --robot (the simulator runs both sets)")
        with study_errors(), open_context() as context:
            info = study_by_reference(context, study)
            folder = models or bc_files.default_models_dir(context.data_dir, info.id)
        evaluation = bc_training.evaluate_models(folder, info.id, info.name)
    written = folder / bc_files.EVALUATION
    emit(evaluation, as_json, lambda r: _render_evaluation(r, written))


def replay_paper_data(
    path: Annotated[Path, typer.Argument(help="The paper's data folder (or one task's).")],
    task: Annotated[str, typer.Option("--task", help="forward or backward.")] = "forward",
    cross_validate: Annotated[
        bool,
        typer.Option("--cross-validate", help="Also refit per participant (leave one out)."),
    ] = False,
    as_json: JsonOption = False,
) -> None:
    """Replay the paper's recorded throws in the simulator against their measured landings."""
    from demoshape.experiments.paper_replay import replay_report

    with usage_errors():
        if task not in ("forward", "backward"):
            raise UsageError("--task must be 'forward' or 'backward'")
        report = replay_report(path, task, cross_validate=cross_validate)
    emit(report, as_json, _render_replay)


def _render_replay(r: dict[str, Any]) -> str:
    c = r["calibration"]
    lines = [
        f"{r['task']}: {r['throws']} throws of {r['participants']} participants; measured mean "
        f"{r['measured_mean_m']:.3f} m, simulated {r['simulated_mean_m']:.3f} m, MAE "
        f"{r['mae_m']:.3f} m, r = {r['correlation']:.3f}, {r['negative']} negative",
        f"calibration: {c['period_s']:.4f} s a sample, push {c['push_speed_m_s']:.3f} m/s, "
        f"elevation {c['elevation_deg']:.1f} deg, released along {c['direction']:+d} x",
    ]
    if "cross_validated" in r:
        v = r["cross_validated"]
        lines.append(
            f"cross-validated: simulated mean {v['simulated_mean_m']:.3f} m, MAE "
            f"{v['mae_m']:.3f} m, r = {v['correlation']:.3f}, {v['negative']} negative"
        )
    return "\n".join(lines)
