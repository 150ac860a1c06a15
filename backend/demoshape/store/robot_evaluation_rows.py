"""Queries and writes over BC evaluations on the robot and their trials.

Typing a trial's landing is a conditional UPDATE (``outcome IS NULL``) whose row count says
whether this transaction stored it, so a second terminal on the same evaluation cannot
overwrite a landing already typed.
"""

from __future__ import annotations

from collections.abc import Sequence
from datetime import datetime

from sqlalchemy import select, update
from sqlalchemy.orm import Session

from demoshape.store.models import RobotEvaluation, RobotEvaluationTrial


def unfinished_evaluations(
    session: Session, study_id: int, test_set: str, models_checksum: str
) -> Sequence[RobotEvaluation]:
    """The unfinished evaluations of the study's models on ``test_set``, newest first."""
    query = (
        select(RobotEvaluation)
        .where(
            RobotEvaluation.study_id == study_id,
            RobotEvaluation.test_set == test_set,
            RobotEvaluation.models_checksum == models_checksum,
            RobotEvaluation.completed_at.is_(None),
        )
        .order_by(RobotEvaluation.id.desc())
    )
    return session.scalars(query).all()


def evaluation(session: Session, evaluation_id: int) -> RobotEvaluation | None:
    """The evaluation with ``evaluation_id``."""
    return session.get(RobotEvaluation, evaluation_id)


def trials(session: Session, evaluation_id: int) -> Sequence[RobotEvaluationTrial]:
    """The evaluation's trials in their stored order."""
    query = select(RobotEvaluationTrial).where(RobotEvaluationTrial.evaluation_id == evaluation_id)
    return session.scalars(query.order_by(RobotEvaluationTrial.position)).all()


def mark_played(session: Session, trial_id: int, played_at: datetime) -> None:
    """Note that the trial's trajectory was (last) played at ``played_at``."""
    statement = (
        update(RobotEvaluationTrial)
        .where(RobotEvaluationTrial.id == trial_id)
        .values(played_at=played_at)
    )
    session.connection().execute(statement)


def enter_outcome(
    session: Session, trial_id: int, outcome: str, landing_m: float | None, entered_at: datetime
) -> bool:
    """Store a trial's outcome; ``False`` when it already had one (or is unknown)."""
    statement = (
        update(RobotEvaluationTrial)
        .where(RobotEvaluationTrial.id == trial_id, RobotEvaluationTrial.outcome.is_(None))
        .values(outcome=outcome, landing_m=landing_m, entered_at=entered_at)
    )
    return bool(session.connection().execute(statement).rowcount == 1)


def pending_count(session: Session, evaluation_id: int) -> int:
    """How many of the evaluation's trials have no outcome yet."""
    query = select(RobotEvaluationTrial.id).where(
        RobotEvaluationTrial.evaluation_id == evaluation_id,
        RobotEvaluationTrial.outcome.is_(None),
    )
    return len(session.scalars(query).all())


def complete(session: Session, evaluation_id: int, completed_at: datetime) -> None:
    """Mark the evaluation complete (every trial has its outcome)."""
    statement = (
        update(RobotEvaluation)
        .where(RobotEvaluation.id == evaluation_id, RobotEvaluation.completed_at.is_(None))
        .values(completed_at=completed_at)
    )
    session.connection().execute(statement)
