"""Refused entries: a throw a station queued that the server refused, kept until dealt with.

A station whose queued throw is refused (412: another station acted first; 409: the session
moved on; 422: not a valid entry) records the refusal here, with the value, the instruction
and the robot position it was typed under (over two features the lateral offset typed and the
robot's y too, so no measurement disappears with the refusal), so every station sees it until
the experimenter re-enters it (a normal submission that names the refusal, stored in the same
transaction: :func:`resolve`) or dismisses it with a reason. Nothing about it changes the
session's state, so none of these writes advances the session's version: the price is that a
station learns of a new refusal from its own list (``GET .../refused-entries``), not from the
session's ETag.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from datetime import datetime
from typing import Any, Literal

from sqlalchemy.exc import IntegrityError
from sqlalchemy.orm import Session

from demoshape.services.context import ServiceContext
from demoshape.services.lookups import find_participant
from demoshape.store import refused as store
from demoshape.store.models import RefusedEntry
from demoshape.study.errors import InvalidInputError, NotFoundError, StateConflictError
from demoshape.study.records import Measurement, measured
from demoshape.study.steps import Step

# Answers after which a queued entry stays queued and is sent again, so never a refusal.
RETRIED_STATUSES = frozenset({401, 429})
RE_ENTERED: Literal["re-entered"] = "re-entered"
DISMISSED: Literal["dismissed"] = "dismissed"
Resolution = Literal["re-entered", "dismissed"]


@dataclass(frozen=True, kw_only=True)
class Refusal(Measurement):
    """What a station knows of a refused entry: the entry as typed (its measurement), what it
    was typed under, why."""

    key: str
    instruction: Mapping[str, Any]
    station: str
    status: int
    reason: str
    typed_at: datetime


@dataclass(frozen=True)
class Recorded:
    """A stored refused entry; ``replayed`` when that entry's refusal was recorded before."""

    entry: RefusedEntry
    replayed: bool = False


def record(context: ServiceContext, participant_id: int, refusal: Refusal) -> Recorded:
    """Keep a refusal of one of the participant's queued entries until it is dealt with.

    Recording the same queued entry (its ``key``) again stores nothing and returns the first
    record, so a station may retry it; the session's version is left alone.
    """
    if not 400 <= refusal.status <= 499 or refusal.status in RETRIED_STATUSES:
        raise InvalidInputError("status", "a refusal is a 4xx answer other than 401 and 429")
    if not refusal.reason.strip():
        raise InvalidInputError("reason", "a refusal says the server's reason")
    try:
        with context.database.writing() as session:
            find_participant(session, participant_id)
            earlier = store.refused_entry_by_key(session, participant_id, refusal.key)
            if earlier is not None:
                return Recorded(earlier, True)
            entry = refusal_row(participant_id, refusal, context.clock())
            session.add(entry)
            session.flush()
            return Recorded(entry)
    except IntegrityError:
        # Another request recorded the same entry meanwhile: that record is the answer.
        with context.database.reading() as session:
            earlier = store.refused_entry_by_key(session, participant_id, refusal.key)
        if earlier is None:
            raise
        return Recorded(earlier, True)


def refusal_row(participant_id: int, refusal: Refusal, now: datetime) -> RefusedEntry:
    """The new row of ``refusal`` (not yet added to a session), its reason stripped."""
    return RefusedEntry(
        participant_id=participant_id,
        idempotency_key=refusal.key,
        **measured(refusal),
        instruction=dict(refusal.instruction),
        station=refusal.station,
        status=refusal.status,
        reason=refusal.reason.strip(),
        typed_at=refusal.typed_at,
        created_at=now,
    )


def open_entries(context: ServiceContext, participant_id: int) -> list[RefusedEntry]:
    """The participant's refused entries nobody has dealt with yet, oldest first."""
    with context.database.reading() as session:
        find_participant(session, participant_id)
        return list(store.open_refused_entries(session, participant_id))


def dismiss(
    context: ServiceContext, participant_id: int, refusal_id: int, reason: str
) -> RefusedEntry:
    """Close a refused entry without storing it, with the experimenter's reason."""
    if not reason.strip():
        raise InvalidInputError("reason", "dismissing a refused entry needs a reason")
    with context.database.writing() as session:
        entry = _open_entry(session, participant_id, refusal_id)
        closed = store.close_refused_entry(
            session, entry.id, context.clock(), DISMISSED, dismiss_reason=reason.strip()
        )
        if not closed:
            raise _dealt_with()
        session.refresh(entry)
        return entry


def check_resolvable(session: Session, participant_id: int, refusal_id: int) -> RefusedEntry:
    """The participant's open refused entry ``refusal_id`` a throw re-enters; a re-entry
    naming any other is refused."""
    return _open_entry(session, participant_id, refusal_id)


def other_step(entry: RefusedEntry, step: Step) -> int | None:
    """The index of the step ``entry`` was typed under, when it is not ``step`` (the one its
    re-entry is stored in); ``None`` when it is, or when the station did not say."""
    typed = entry.instruction.get("step_index")
    return typed if isinstance(typed, int) and typed != step.index else None


def resolve(session: Session, refusal_id: int, demonstration_id: int, closed_at: datetime) -> None:
    """Close a refused entry as re-entered by ``demonstration_id``, in the caller's transaction
    (the one that stores the demonstration), so the two are committed together or not at all.
    """
    closed = store.close_refused_entry(
        session, refusal_id, closed_at, RE_ENTERED, demonstration_id=demonstration_id
    )
    if not closed:
        raise _dealt_with()


def resolution(stored: str) -> Resolution:
    """A stored resolution as its kind (the column holds nothing else)."""
    if stored == RE_ENTERED:
        return RE_ENTERED
    if stored == DISMISSED:
        return DISMISSED
    raise ValueError(f"unknown resolution {stored!r}")


def _open_entry(session: Session, participant_id: int, refusal_id: int) -> RefusedEntry:
    entry = store.refused_entry(session, refusal_id)
    if entry is None or entry.participant_id != participant_id:
        raise NotFoundError(f"participant {participant_id} has no refused entry {refusal_id}")
    if entry.closed_at is not None:
        raise _dealt_with()
    return entry


def _dealt_with() -> StateConflictError:
    return StateConflictError("this refused entry was already dealt with (re-entered or dismissed)")
