"""Behavioural cloning from a stored study and its evaluation (paper §IV-B.5, §V-B.2).

A models folder holds one policy per task and condition, ``<task>-<condition>.pt`` (weights,
metadata and checksum, :mod:`demoshape.learning.persistence`), the manifest ``models.json``
(the study, each file's checksum) and, once evaluated, ``evaluation.json``: the landing
errors e_dist per task, test set and condition that ``demoshape analyze --bc`` and the API
include, and the replay fidelity of the simulator that measured them. The default folder is
``<data_dir>/bc/study-<id>``. Every file is written to a temporary name and renamed, so a
failed run leaves the folder as it was.
"""

from __future__ import annotations

import json
import os
import tempfile
from collections.abc import Iterator, Mapping
from contextlib import contextmanager
from pathlib import Path
from typing import Any

from demoshape.analysis.study_analysis import LandingErrors
from demoshape.learning.bc import BCConfig, BCPolicy, train_bc
from demoshape.learning.dataset import transitions
from demoshape.learning.evaluation import LandingFunction, evaluate
from demoshape.learning.persistence import ModelFileError, load_policy, save_policy
from demoshape.learning.robot_trials import hand_position
from demoshape.services.analysis_records import training_pools
from demoshape.services.exports import StudyRecords
from demoshape.sim.rollout import BallisticSimulator
from demoshape.sim.tasks import calibration, task_config

MANIFEST = "models.json"
EVALUATION = "evaluation.json"
MANIFEST_SCHEMA = "demoshape-bc-models/1"
EVALUATION_SCHEMA = "demoshape-bc-evaluation/1"


class BCRunError(ValueError):
    """A models folder or its files do not fit the study, or there is nothing to train on."""


def default_models_dir(data_dir: Path, study_id: int) -> Path:
    """Where ``train-bc`` puts a study's models unless told otherwise."""
    return Path(data_dir) / "bc" / f"study-{study_id}"


def model_name(task: str, condition: str) -> str:
    """The file name of one task's and condition's policy."""
    return f"{task}-{condition}.pt"


@contextmanager
def _replacing(path: Path) -> Iterator[Path]:
    """A temporary file next to ``path`` that replaces it when the block succeeds."""
    path.parent.mkdir(parents=True, exist_ok=True, mode=0o700)
    handle, name = tempfile.mkstemp(prefix=f".{path.name}-", dir=path.parent)
    os.close(handle)
    temporary = Path(name)
    try:
        yield temporary
        temporary.replace(path)
    finally:
        temporary.unlink(missing_ok=True)


def _write_json(path: Path, content: Mapping[str, Any]) -> None:
    with _replacing(path) as temporary:
        temporary.write_text(json.dumps(content, indent=2) + "\n", encoding="utf-8")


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
        with _replacing(directory / name) as temporary:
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
    _write_json(directory / MANIFEST, manifest)
    (directory / EVALUATION).unlink(missing_ok=True)
    return manifest


def _read_json(path: Path, schema: str) -> dict[str, Any]:
    if not path.is_file():
        raise BCRunError(f"{path}: missing file")
    try:
        content = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError) as exc:
        raise BCRunError(f"{path}: cannot read: {exc}") from exc
    except json.JSONDecodeError as exc:
        raise BCRunError(f"{path}:{exc.lineno}: not JSON: {exc.msg}") from exc
    if not isinstance(content, dict) or content.get("schema_version") != schema:
        raise BCRunError(f"{path}: not a {schema} file")
    return content


def _check_study(path: Path, content: Mapping[str, Any], study_id: int, name: str) -> None:
    """By the study's id (a rename keeps it), or by its name in files written before the id."""
    study = content.get("study")
    if isinstance(study, dict) and "id" in study:
        same = study["id"] == study_id
    else:
        same = isinstance(study, dict) and study.get("name") == name
    if not same:
        raise BCRunError(f"{path}: made for another study, not {name!r} (id {study_id})")


def load_models(directory: Path, study_id: int, study_name: str) -> dict[tuple[str, str], BCPolicy]:
    """The policies listed in the manifest, each verified against its checksum."""
    path = Path(directory) / MANIFEST
    manifest = _read_json(path, MANIFEST_SCHEMA)
    _check_study(path, manifest, study_id, study_name)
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
    _write_json(directory / EVALUATION, evaluation)
    return evaluation


def read_evaluation(directory: Path, study_id: int, study_name: str) -> dict[str, LandingErrors]:
    """Per task the landing errors of ``evaluation.json`` (test set -> condition -> e_dist)."""
    path = Path(directory) / EVALUATION
    evaluation = _read_json(path, EVALUATION_SCHEMA)
    _check_study(path, evaluation, study_id, study_name)
    result: dict[str, LandingErrors] = {}
    try:
        for task, test_sets in evaluation["tasks"].items():
            result[str(task)] = {
                str(s["name"]): {str(c): [float(v) for v in e] for c, e in s["errors"].items()}
                for s in test_sets
            }
    except (KeyError, TypeError, ValueError, AttributeError) as exc:
        raise BCRunError(f"{path}: malformed evaluation ({exc!r})") from exc
    return result
