"""BC evaluations on the robot as stored rows: opened (or resumed), played, typed, analysed.

An evaluation is opened with every trial it will make, in its drawn order and with the
trajectory each plays, in one transaction; from then on each typed landing is its own
committed write, so an evaluation that stops (Ctrl-C, a lost robot, a closed terminal) has
lost nothing typed, and the same command resumes it at its first trial without an outcome,
with the stored order and trajectories. An evaluation is resumed when it is unfinished and
was made for the same study, test set, targets and models (the manifest's checksum); other
models start an evaluation of their own. The price of storing trajectories up front: the
hand opening they hold is the one read when the evaluation was opened.
"""

from __future__ import annotations

import hashlib
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from demoshape.experiments import bc_training
from demoshape.learning.bc import BCPolicy
from demoshape.learning.robot_trials import (
    PlannedTrial,
    TrialOutcome,
    analyse,
    as_rows,
    played_throw,
    policies_by_task,
    trial_order,
)
from demoshape.services import bc_files
from demoshape.services.context import ServiceContext
from demoshape.services.studies import StudyInfo
from demoshape.sim.tasks import task_config
from demoshape.store import robot_evaluation_rows as store
from demoshape.store.models import RobotEvaluation, RobotEvaluationTrial
from demoshape.study.errors import NotFoundError, StateConflictError

MEASURED = "measured"
SKIPPED = "skipped"


@dataclass(frozen=True)
class TargetSet:
    """The targets of an evaluation: a paper's test set by name, or a file's list."""

    name: str
    targets: tuple[float, ...]


@dataclass(frozen=True)
class Trial:
    """A stored trial: its place, what it throws, and its outcome once typed."""

    id: int
    position: int
    planned: PlannedTrial
    joints: tuple[tuple[float, ...], ...]
    outcome: str | None
    landing_m: float | None
    beyond_limits_rad: float


@dataclass(frozen=True)
class EvaluationRun:
    """A stored evaluation and its trials; ``resumed`` when it existed before this call."""

    id: int
    study: StudyInfo
    target_set: TargetSet
    seed: int
    robot_url: str
    trials: tuple[Trial, ...]
    resumed: bool

    @property
    def pending(self) -> tuple[Trial, ...]:
        """The trials without an outcome, in order."""
        return tuple(t for t in self.trials if t.outcome is None)


def models_checksum(directory: Path) -> str:
    """sha256 of the models folder's manifest, which lists every model's checksum."""
    path = Path(directory) / bc_files.MANIFEST
    try:
        return hashlib.sha256(path.read_bytes()).hexdigest()
    except OSError as exc:
        raise bc_files.BCRunError(f"{path}: cannot read: {exc.strerror}") from None


def play_duration_s(task: str, samples: int) -> float:
    """How long a throw of ``samples`` samples is played: the task's fitted time base, the
    time between two samples of the paper's recordings (:mod:`demoshape.sim.tasks`)."""
    return task_config(task).release.period_s * (samples - 1)


def _trial(row: RobotEvaluationTrial) -> Trial:
    return Trial(
        id=row.id,
        position=row.position,
        planned=PlannedTrial(row.task, row.condition, row.target_m),
        joints=tuple(tuple(float(v) for v in r) for r in row.joints),
        outcome=row.outcome,
        landing_m=row.landing_m,
        beyond_limits_rad=row.beyond_limits_rad,
    )


def _run(
    context: ServiceContext, row: RobotEvaluation, study: StudyInfo, resumed: bool
) -> EvaluationRun:
    with context.database.reading() as session:
        trials = tuple(_trial(t) for t in store.trials(session, row.id))
    return EvaluationRun(
        id=row.id,
        study=study,
        target_set=TargetSet(row.test_set, tuple(float(x) for x in row.targets)),
        seed=row.seed,
        robot_url=row.robot_url,
        trials=trials,
        resumed=resumed,
    )


def _trial_rows(
    policies: Mapping[tuple[str, str], BCPolicy],
    targets: Sequence[float],
    seed: int,
    hand_opening: float,
) -> list[RobotEvaluationTrial]:
    grouped = policies_by_task(policies)
    conditions = sorted({c for _, c in policies})
    for task in grouped:
        task_config(task)  # an uncalibrated task has no time base to play at: refused first
    order = trial_order(sorted(grouped), conditions, targets, seed)
    rows = []
    for k, p in enumerate(order):
        if p.condition not in grouped[p.task]:
            continue
        played = played_throw(grouped[p.task][p.condition], p.target_m, hand_opening)
        rows.append(
            RobotEvaluationTrial(
                position=k,
                task=p.task,
                condition=p.condition,
                target_m=p.target_m,
                joints=as_rows(played.joints),
                beyond_limits_rad=played.beyond_limits_rad,
            )
        )
    return rows


def open_evaluation(
    context: ServiceContext,
    study: StudyInfo,
    models_dir: Path,
    target_set: TargetSet,
    seed: int,
    robot_url: str,
    hand_opening: float,
) -> EvaluationRun:
    """The unfinished evaluation of these models on these targets, else a new one with its
    trials drawn from ``seed`` (the seed is ignored when one is resumed)."""
    checksum = models_checksum(models_dir)
    policies = bc_training.load_models(models_dir, study.id, study.name)
    with context.database.reading() as session:
        for row in store.unfinished_evaluations(session, study.id, target_set.name, checksum):
            if tuple(float(x) for x in row.targets) == target_set.targets:
                return _run(context, row, study, resumed=True)
    trials = _trial_rows(policies, target_set.targets, seed, hand_opening)
    with context.database.writing() as session:
        row = RobotEvaluation(
            study_id=study.id,
            test_set=target_set.name,
            targets=list(target_set.targets),
            seed=seed,
            models_dir=str(models_dir),
            models_checksum=checksum,
            robot_url=robot_url,
            created_at=context.clock(),
        )
        session.add(row)
        session.flush()
        for trial in trials:
            trial.evaluation_id = row.id
        session.add_all(trials)
    return _run(context, row, study, resumed=False)


def record_played(context: ServiceContext, trial_id: int) -> None:
    """Note that a trial's trajectory was just played."""
    with context.database.writing() as session:
        store.mark_played(session, trial_id, context.clock())


def record_outcome(
    context: ServiceContext, evaluation_id: int, trial_id: int, landing_m: float | None
) -> None:
    """Store a trial's typed landing (None: skipped), completing the evaluation with its
    last trial; :class:`StateConflictError` when the trial already has an outcome."""
    outcome = SKIPPED if landing_m is None else MEASURED
    with context.database.writing() as session:
        now = context.clock()
        if not store.enter_outcome(session, trial_id, outcome, landing_m, now):
            raise StateConflictError(f"trial {trial_id} already has its landing")
        if store.pending_count(session, evaluation_id) == 0:
            store.complete(session, evaluation_id, now)


def evaluation_result(context: ServiceContext, evaluation_id: int) -> dict[str, Any]:
    """The evaluation, its trials and, per task, the paper's table over what was typed."""
    with context.database.reading() as session:
        row = store.evaluation(session, evaluation_id)
        if row is None:
            raise NotFoundError(f"no robot evaluation {evaluation_id}")
        trials = [_trial(t) for t in store.trials(session, evaluation_id)]
        fields = {
            "evaluation": row.id,
            "study": {"id": row.study_id},
            "test_set": row.test_set,
            "targets": list(row.targets),
            "seed": row.seed,
            "robot": row.robot_url,
            "models": {"folder": row.models_dir, "manifest_sha256": row.models_checksum},
            "complete": row.completed_at is not None,
        }
    outcomes = [TrialOutcome(t.planned, t.landing_m) for t in trials if t.outcome is not None]
    return fields | {
        "entered": len(outcomes),
        "clipped": sum(t.beyond_limits_rad > 0 for t in trials),
        "trials": [
            {
                "position": t.position,
                "task": t.planned.task,
                "condition": t.planned.condition,
                "target_m": t.planned.target_m,
                "outcome": t.outcome,
                "landing_m": t.landing_m,
                "beyond_limits_rad": t.beyond_limits_rad,
            }
            for t in trials
        ],
        "tasks": analyse(row.test_set, outcomes),
    }
