"""Briefings: a condition's briefing shown to the experimenter at the start of its blocks.

A briefing shown is kept in a table of its own (``briefings_shown``), one row per participant
and step, rather than as a session event: the session's derivation reads every session event,
so an event would have to advance the session's version (or be filtered out everywhere the
events are read) for the records cache to stay right. A table derive never reads needs
neither: recording a briefing leaves the version, the ETag and the cached session as they
were, and gates nothing (a script posts a block's throws without one). The unique
(participant, step) pair makes recording idempotent, concurrent requests included. The price:
the session's answer does not say whether a briefing was shown; a station asks
:func:`shown` (``GET .../briefings``).
"""

from __future__ import annotations

from dataclasses import dataclass
from datetime import datetime

from sqlalchemy.exc import IntegrityError

from demoshape.services.context import ServiceContext
from demoshape.services.lookups import find_participant
from demoshape.store import session_notes as store
from demoshape.store.models import BriefingShown, Participant
from demoshape.study.errors import StateConflictError
from demoshape.study.steps import StepKind, plan_steps


@dataclass(frozen=True)
class Shown:
    """A briefing shown at a step; ``replayed`` when it had been recorded before."""

    step_index: int
    condition: str
    text: str
    shown_at: datetime
    replayed: bool = False


def record(context: ServiceContext, participant_id: int, step_index: int) -> Shown:
    """Record that the briefing of the block at ``step_index`` was shown (once per step).

    The step must be one of the participant's blocks whose condition has a briefing (else
    :class:`StateConflictError`: the session has no such block); recording it again stores
    nothing.
    """
    text = ""
    try:
        with context.database.writing() as session:
            participant = find_participant(session, participant_id)
            text, condition = _briefing_at(context, participant, step_index)
            earlier = store.briefing_shown(session, participant_id, step_index)
            if earlier is not None:
                return _shown(earlier, text, replayed=True)
            row = BriefingShown(
                participant_id=participant_id,
                step_index=step_index,
                condition=condition,
                shown_at=context.clock(),
            )
            session.add(row)
            session.flush()
            return _shown(row, text)
    except IntegrityError:
        # Another station recorded the same step meanwhile: that record is the answer.
        with context.database.reading() as session:
            earlier = store.briefing_shown(session, participant_id, step_index)
        if earlier is None:
            raise
        return _shown(earlier, text, replayed=True)


def shown(context: ServiceContext, participant_id: int) -> list[Shown]:
    """The briefings recorded as shown for the participant, by step."""
    with context.database.reading() as session:
        participant = find_participant(session, participant_id)
        protocol = context.protocol_of_participant(participant)
        rows = store.briefings_shown(session, participant_id)
        return [_shown(row, protocol.briefing(row.condition) or "") for row in rows]


def _briefing_at(
    context: ServiceContext, participant: Participant, step_index: int
) -> tuple[str, str]:
    protocol = context.protocol_of_participant(participant)
    steps = plan_steps(protocol, participant.condition_order, participant.task_order)
    step = steps[step_index] if 0 <= step_index < len(steps) else None
    if step is None or step.kind is not StepKind.BLOCK or step.condition is None:
        raise StateConflictError(f"step {step_index} is not one of the session's blocks")
    text = protocol.briefing(step.condition)
    if text is None:
        raise StateConflictError(f"the protocol has no briefing for the {step.condition} condition")
    return text, step.condition


def _shown(row: BriefingShown, text: str, *, replayed: bool = False) -> Shown:
    return Shown(row.step_index, row.condition, text, row.shown_at, replayed)
