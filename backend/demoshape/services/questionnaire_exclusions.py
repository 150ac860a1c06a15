"""Excluding a questionnaire answer from the analysis, with a reason, and undoing it.

Each decision (excluded, or included again) is an appended row with its reason, who decided
and when; the newest is in effect, so nothing is overwritten and the JSON export lists them
all. Excluding an answer already excluded, or including one that is not, is a conflict (409)
rather than a silent no-op, so two experimenters deciding at once cannot both believe they
changed it. The participant's row is held while deciding. The answer itself is kept and
exported; only the analysis leaves it out. The session's version is left alone: the session
does not derive from these rows.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from datetime import datetime

from demoshape.services.context import ServiceContext
from demoshape.services.lookups import find_participant
from demoshape.store import repositories as repo
from demoshape.store import session_notes as store
from demoshape.store.models import QuestionnaireExclusion
from demoshape.study.errors import InvalidInputError, StateConflictError

MAX_REASON = 1000


@dataclass(frozen=True)
class ExclusionDecision:
    """One decision on a questionnaire answer."""

    excluded: bool
    reason: str
    decided_by: str
    decided_at: datetime


@dataclass(frozen=True)
class ExclusionState:
    """Whether the participant's answer is excluded now, and every decision so far."""

    participant_id: int
    excluded: bool
    decisions: tuple[ExclusionDecision, ...]


def exclude(
    context: ServiceContext, participant_id: int, reason: str, actor: str
) -> ExclusionState:
    """Leave the participant's questionnaire answer out of the analysis, for ``reason``."""
    return _decide(context, participant_id, True, reason, actor)


def include(
    context: ServiceContext, participant_id: int, reason: str, actor: str
) -> ExclusionState:
    """Count an excluded questionnaire answer in the analysis again, for ``reason``."""
    return _decide(context, participant_id, False, reason, actor)


def state(context: ServiceContext, participant_id: int) -> ExclusionState:
    """The decisions on the participant's questionnaire answer."""
    with context.database.reading() as session:
        find_participant(session, participant_id)
        return _state(participant_id, store.exclusions(session, participant_id))


def is_excluded(rows: Sequence[QuestionnaireExclusion]) -> bool:
    """Whether the newest of a participant's decisions (oldest first) excludes the answer."""
    return bool(rows) and rows[-1].excluded


def decision(row: QuestionnaireExclusion) -> ExclusionDecision:
    """A stored decision."""
    return ExclusionDecision(row.excluded, row.reason, row.decided_by, row.created_at)


def _decide(
    context: ServiceContext, participant_id: int, excluded: bool, reason: str, actor: str
) -> ExclusionState:
    reason = reason.strip()
    if not reason:
        raise InvalidInputError("reason", "an exclusion and its undoing need a reason")
    if len(reason) > MAX_REASON:
        raise InvalidInputError("reason", f"a reason has at most {MAX_REASON} characters")
    with context.database.writing() as session:
        find_participant(session, participant_id, lock=True)
        if repo.questionnaire_response(session, participant_id) is None:
            raise StateConflictError("the participant has not answered the questionnaire")
        rows = list(store.exclusions(session, participant_id))
        if is_excluded(rows) == excluded:
            raise StateConflictError(
                "the answer is already excluded from the analysis"
                if excluded
                else "the answer is not excluded from the analysis"
            )
        row = QuestionnaireExclusion(
            participant_id=participant_id,
            excluded=excluded,
            reason=reason,
            decided_by=actor,
            created_at=context.clock(),
        )
        session.add(row)
        session.flush()
        rows.append(row)
        return _state(participant_id, rows)


def _state(participant_id: int, rows: Sequence[QuestionnaireExclusion]) -> ExclusionState:
    return ExclusionState(participant_id, is_excluded(rows), tuple(decision(r) for r in rows))
