"""Session steps the experimenter takes: end familiarisation, pause, resume, withdraw.

Each is an appended event (nothing is overwritten) that advances the session's version.
"""

from __future__ import annotations

from demoshape.services.context import ServiceContext
from demoshape.services.session_state import (
    advance,
    checked,
    committed,
    current,
    records_for_write,
)
from demoshape.store import repositories as repo
from demoshape.store.models import SessionEvent
from demoshape.study.session import EventKind, check_event
from demoshape.study.snapshot import SessionSnapshot


def end_familiarisation(
    context: ServiceContext,
    participant_id: int,
    reason: str | None,
    expected_version: int | None = None,
) -> SessionSnapshot:
    """The experimenter ends the current familiarisation step."""
    return _append_event(
        context, participant_id, EventKind.FAMILIARISATION_ENDED, reason, expected_version
    )


def pause(
    context: ServiceContext,
    participant_id: int,
    reason: str | None,
    expected_version: int | None = None,
) -> SessionSnapshot:
    """Pause the session (no throws are accepted until it resumes)."""
    return _append_event(context, participant_id, EventKind.PAUSE, reason, expected_version)


def resume(
    context: ServiceContext,
    participant_id: int,
    reason: str | None,
    expected_version: int | None = None,
) -> SessionSnapshot:
    """Resume a paused session."""
    return _append_event(context, participant_id, EventKind.RESUME, reason, expected_version)


def withdraw(
    context: ServiceContext,
    participant_id: int,
    reason: str | None,
    expected_version: int | None = None,
) -> SessionSnapshot:
    """Withdraw the participant (final; they no longer count for counterbalancing)."""
    return _append_event(context, participant_id, EventKind.WITHDRAW, reason, expected_version)


def _append_event(
    context: ServiceContext,
    participant_id: int,
    kind: EventKind,
    reason: str | None,
    expected_version: int | None,
) -> SessionSnapshot:
    with context.database.writing() as session:
        records = records_for_write(context, session, participant_id)
        # The state's refusal first: a precondition is ignored when the request would fail
        # without it (RFC 9110, 13.2.1).
        check_event(current(context, records).view, kind)
        index = check_event(checked(context, session, records, expected_version).view, kind)
        participant = records.participant
        event = SessionEvent(
            participant_id=participant_id,
            kind=kind.value,
            step_index=index,
            reason=reason,
            created_at=context.clock(),
        )
        repo.insert_new(session, event)
        advance(session, participant)
    records.events.append(event)
    return committed(context, records, participant)
