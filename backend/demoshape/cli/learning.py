"""Behavioural cloning on a stored study: ``train-bc`` and ``evaluate-bc`` (§V-B)."""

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
    from demoshape.learning.bc import BCConfig
    from demoshape.services import bc_runs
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
        policies = bc_runs.train_study(records, conditions, config, progress=not as_json)
        folder = out or bc_runs.default_models_dir(context.data_dir, records.study_id)
        manifest = bc_runs.save_models(folder, records, policies) | {"folder": str(folder)}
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


def evaluate_bc(
    study: StudyOption,
    models: Annotated[Path, typer.Option("--models", help="The folder train-bc wrote.")],
    as_json: JsonOption = False,
) -> None:
    """Roll the study's BC policies out in the simulated Pepper on the paper's test sets."""
    from demoshape.services import bc_runs
    from demoshape.services.context import open_context
    from demoshape.services.studies import study_by_reference
    from demoshape.sim import BallisticSimulator, hand_positions

    def fk(q: Any) -> Any:
        return hand_positions(q)[0]

    with usage_errors():
        with study_errors(), open_context() as context:
            info = study_by_reference(context, study)
        with BallisticSimulator() as sim:
            evaluation = bc_runs.evaluate_models(
                models, info.id, info.name, fk, sim.landing_distance
            )
    emit(
        evaluation,
        as_json,
        lambda r: (
            "\n".join(
                f"{task} {s['name']}: "
                + ", ".join(
                    f"{c} e_dist {v['mean']:.3f} (SD {v['sd']:.3f})"
                    for c, v in s["summaries"].items()
                )
                for task, sets in r["tasks"].items()
                for s in sets
            )
            + f"\nresults written to {models / bc_runs.EVALUATION}"
        ),
    )
