"""Behavioural cloning from a stored study and its evaluation (paper §IV-B.5, §V-B.2).

Trains one policy per task and condition on the study's complete blocks, saves them with
their manifest, and evaluates them in each task's calibrated simulator, with the replay
fidelity of the simulator that measured them; the folder's layout and the reading of its
files are :mod:`demoshape.services.bc_files`.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

from demoshape.learning.bc import BCConfig, BCPolicy, train_bc
from demoshape.learning.dataset import transitions
from demoshape.learning.evaluation import LandingFunction, evaluate
from demoshape.learning.persistence import ModelFileError, load_policy, save_policy
from demoshape.learning.robot_trials import hand_position
from demoshape.services.analysis_records import training_pools
from demoshape.services.bc_files import (
    EVALUATION,
    EVALUATION_SCHEMA,
    MANIFEST,
    MANIFEST_SCHEMA,
    BCRunError,
    check_study,
    model_name,
    read_json,
    replacing,
    write_json,
)
from demoshape.services.exports import StudyRecords
from demoshape.sim.tasks import calibration, task_config
from demoshape.sim.throw_simulator import BallisticSimulator


def train_study(
    records: StudyRecords,
    conditions: list[str],
    config: BCConfig,
    progress: bool = False,
) -> dict[tuple[str, str], BCPolicy]:
    """One policy per task and condition from the complete blocks' demonstrations.

    Each pools every participant's demonstrations of that task and condition; the state's
    x_targ is the demonstration's measured landing distance.
    """
    pools = training_pools(records)
    policies: dict[tuple[str, str], BCPolicy] = {}
    for task, by_condition in pools.items():
        for condition in conditions:
            demos = by_condition.get(condition, [])
            if not demos:
                continue
            participants = sorted({d.participant for d in demos})
            policies[(task, condition)] = train_bc(
                transitions(demos),
                condition=condition,
                participants=participants,
                config=config,
                progress=progress,
            )
    if not policies:
        raise BCRunError(
            f"study {records.name!r} has no complete block with trajectories under "
            f"{' or '.join(conditions)}"
        )
    return policies


def save_models(
    directory: Path, records: StudyRecords, policies: Mapping[tuple[str, str], BCPolicy]
) -> dict[str, Any]:
    """Write the policies and the manifest; returns the manifest.

    An ``evaluation.json`` of earlier models is removed: it no longer describes the folder.
    """
    directory = Path(directory)
    models = []
    for (task, condition), policy in sorted(policies.items()):
        name = model_name(task, condition)
        with replacing(directory / name) as temporary:
            checksum = save_policy(policy, temporary)
        models.append(
            {
                "task": task,
                "condition": condition,
                "file": name,
                "checksum": checksum,
                "participants": list(policy.metadata.participants),
                "transitions": policy.metadata.transitions,
                "epochs": policy.metadata.config.epochs,
                "seed": policy.metadata.config.seed,
                "first_loss": policy.metadata.losses[0],
                "final_loss": policy.metadata.final_loss,
                "training_seconds": policy.metadata.training_seconds,
            }
        )
    manifest = {
        "schema_version": MANIFEST_SCHEMA,
        "study": {"id": records.study_id, "name": records.name},
        "protocol_checksum": records.protocol_checksum,
        "models": models,
    }
    write_json(directory / MANIFEST, manifest)
    (directory / EVALUATION).unlink(missing_ok=True)
    return manifest


def load_models(directory: Path, study_id: int, study_name: str) -> dict[tuple[str, str], BCPolicy]:
    """The policies listed in the manifest, each verified against its checksum."""
    path = Path(directory) / MANIFEST
    manifest = read_json(path, MANIFEST_SCHEMA)
    check_study(path, manifest, study_id, study_name)
    policies: dict[tuple[str, str], BCPolicy] = {}
    for entry in manifest.get("models", []):
        try:
            file, task, condition = (str(entry[k]) for k in ("file", "task", "condition"))
        except (KeyError, TypeError) as exc:
            raise BCRunError(f"{path}: malformed model entry {entry!r}") from exc
        try:
            policy = load_policy(Path(directory) / file)
        except ModelFileError as exc:
            # torch's explanations run over several lines; the first one names the problem.
            raise BCRunError(str(exc).splitlines()[0]) from exc
        if policy.metadata.condition != condition:
            raise BCRunError(f"{path}: {file} is not a {condition} model")
        policies[(task, condition)] = policy
    if not policies:
        raise BCRunError(f"{path}: lists no models")
    return policies


def replay_fidelity(task: str) -> dict[str, Any]:
    """How faithfully the task's simulator replays the paper's recordings (sim/tasks.py)."""
    entry = calibration(task)
    return {
        "in_sample": entry.in_sample.as_dict(),
        "cross_validated": entry.cross_validated.as_dict(),
    }


def evaluate_models(directory: Path, study_id: int, study_name: str) -> dict[str, Any]:
    """Roll every task's policies out on the paper's test sets in that task's calibrated
    simulator, each trajectory thrown as the robot plays it (clamped to the arm's joint
    limits, as ``evaluate-on-robot`` clips it); writes ``evaluation.json``, with each
    simulator's replay fidelity.

    A task the simulator is not calibrated for raises
    :class:`~demoshape.sim.tasks.UncalibratedTaskError` before anything is evaluated.
    """
    directory = Path(directory)
    policies = load_models(directory, study_id, study_name)
    names = sorted({t for t, _ in policies})
    configs = {task: task_config(task) for task in names}
    tasks: dict[str, list[dict[str, Any]]] = {}
    for task in names:
        per = {c: p for (t, c), p in policies.items() if t == task}
        with BallisticSimulator(configs[task]) as simulator:
            land: LandingFunction = simulator.landing_within_limits
            tasks[task] = [r.as_dict() for r in evaluate(per, hand_position, land)]
    evaluation = {
        "schema_version": EVALUATION_SCHEMA,
        "study": {"id": study_id, "name": study_name},
        "tasks": tasks,
        "replay_fidelity": {task: replay_fidelity(task) for task in names},
    }
    write_json(directory / EVALUATION, evaluation)
    return evaluation
