"""A participant's session read and written through the records cache.

Every write to a session reads the participant's lock version inside a write transaction
(holding the row), derives the state from their records (the cached ones when the row says
they are current, else the database's), checks the version the writer saw and records the
step ends only the time derived (:func:`checked`), lets the domain's guards check the step,
appends its rows and advances the lock version, so two writers acting on the same participant
at once cannot both succeed. Only once committed are the records and the session after the
write cached (:func:`committed`): a failed commit leaves the cache as it was.
"""

from __future__ import annotations

from collections import defaultdict
from collections.abc import Sequence
from datetime import timedelta

from sqlalchemy.orm import Session

from demoshape.services.context import ServiceContext
from demoshape.services.lookups import find_participant
from demoshape.services.records_cache import SessionRecords
from demoshape.store import repositories as repo
from demoshape.store.models import Demonstration, Participant, SessionEvent
from demoshape.study.errors import (
    NotFoundError,
    PlannerNotReadyError,
    StaleVersionError,
    StateConflictError,
)
from demoshape.study.instructions import next_instruction, waiting_instruction
from demoshape.study.session import EventKind, derive
from demoshape.study.snapshot import SessionSnapshot


def read_records(session: Session, participant: Participant) -> SessionRecords:
    """The participant's records as the database holds them."""
    return read_many(session, [participant])[0]


def read_many(session: Session, participants: Sequence[Participant]) -> list[SessionRecords]:
    """Each participant's records as the database holds them, in one query per table."""
    ids = [p.id for p in participants]
    demonstrations: dict[int, list[Demonstration]] = defaultdict(list)
    for demonstration in repo.demonstrations_of(session, ids):
        demonstrations[demonstration.participant_id].append(demonstration)
    events: dict[int, list[SessionEvent]] = defaultdict(list)
    for event in repo.events_of(session, ids):
        events[event.participant_id].append(event)
    answered = repo.answered_among(session, ids)
    return [
        SessionRecords(p, demonstrations[p.id], events[p.id], p.id in answered)
        for p in participants
    ]


def cached_records(
    context: ServiceContext, session: Session, participants: Sequence[Participant]
) -> list[SessionRecords]:
    """Each participant's records: from the cache where it holds the row's lock version, the
    others read together (:func:`read_many`) and cached."""
    found = [context.records.get(p.id, p.lock_version) for p in participants]
    missing = [p for p, records in zip(participants, found, strict=True) if records is None]
    read = iter(read_many(session, missing) if missing else [])
    every: list[SessionRecords] = []
    for records in found:
        if records is None:
            records = next(read)
            context.records.put(records.participant.id, records.participant.lock_version, records)
        every.append(records)
    return every


def derive_snapshot(
    context: ServiceContext, participant: Participant, records: SessionRecords
) -> SessionSnapshot:
    """The session derived from ``records`` now, with the instruction in effect (in an
    active block whose planner is not ready: one that says so, never cached)."""
    protocol = context.protocol_of_participant(participant)
    view = derive(
        protocol,
        participant,
        records.demonstrations,
        records.events,
        records.answered,
        context.clock(),
    )
    planner = None
    if view.current is not None and view.current.step.condition == "active":
        try:
            planner = context.active_planner(protocol)
        except PlannerNotReadyError as exc:
            return SessionSnapshot(participant, view, waiting_instruction(view, exc.status))
    return SessionSnapshot(participant, view, next_instruction(view, planner))


def cached_snapshot(
    context: ServiceContext, session: Session, participant: Participant
) -> SessionSnapshot:
    """The session from the cache (records and, when timeless, the derived snapshot), or
    from the database; what was read or derived is cached."""
    return cached_snapshots(context, session, [participant])[0]


def cached_snapshots(
    context: ServiceContext, session: Session, participants: Sequence[Participant]
) -> list[SessionSnapshot]:
    """Each participant's session as :func:`cached_snapshot` gives it, the records missing
    from the cache read together."""
    return [snapshot_of(context, r) for r in cached_records(context, session, participants)]


def snapshot_of(context: ServiceContext, records: SessionRecords) -> SessionSnapshot:
    """The session derived from cached ``records``: the snapshot they carry, else derived now
    and, when timeless, cached with them."""
    if records.snapshot is not None:
        return records.snapshot
    snapshot = derive_snapshot(context, records.participant, records)
    if snapshot.timeless:
        records.snapshot = snapshot
        context.records.put(records.participant.id, records.participant.lock_version, records)
    return snapshot


def current(context: ServiceContext, records: SessionRecords) -> SessionSnapshot:
    """The session derived from ``records``: the cached snapshot when they carry one."""
    if records.snapshot is not None:
        return records.snapshot
    return derive_snapshot(context, records.participant, records)


def records_for_write(
    context: ServiceContext, session: Session, participant_id: int
) -> SessionRecords:
    """The participant's records for a write, its row held to the end of the transaction.

    When the cache holds the row's lock version, they come from it: one single-column read
    instead of the ORM's load of the row and the session. The cached participant is not
    in ``session``, and nothing read here is cached: the caller caches only once committed.
    """
    version = repo.locked_lock_version(session, participant_id)
    if version is None:
        raise NotFoundError(f"there is no participant {participant_id}")
    records = context.records.get(participant_id, version)
    if records is None:
        return read_records(session, find_participant(session, participant_id, lock=True))
    return records


def checked(
    context: ServiceContext, session: Session, records: SessionRecords, expected: int | None
) -> SessionSnapshot:
    """The session ``records`` (read for a write) give now, ready for the write.

    Given ``expected``, a session at another version than that is refused
    (:class:`StaleVersionError`). The step ends only the time derived are then recorded, one
    event each at the time its limit passed, and the lock version advanced past them:
    ``records`` hold those events and the participant at its new lock version, and the
    session no longer depends on the time for them.
    """
    snapshot = current(context, records)
    if expected is not None and snapshot.version != expected:
        raise StaleVersionError(expected, snapshot.version)
    pending = snapshot.view.unrecorded_time_limits
    if not pending:
        return snapshot
    participant = records.participant
    for offset, index in enumerate(pending):
        status = snapshot.view.steps[index].familiarisation
        assert status is not None and status.started_at is not None  # ended by its time limit
        event = SessionEvent(
            participant_id=participant.id,
            kind=EventKind.FAMILIARISATION_TIMED_OUT.value,
            step_index=index,
            reason=None,
            created_at=status.started_at + timedelta(seconds=status.time_limit_s),
        )
        repo.insert_new(session, event)
        records.events.append(event)
        seen = participant.lock_version + offset
        if not repo.advance_lock_version(session, participant.id, seen):
            raise StateConflictError("the session changed at the same time; reload it")
    records.participant = repo.with_lock_version(
        participant, participant.lock_version + len(pending)
    )
    records.snapshot = None
    return derive_snapshot(context, records.participant, records)


def advance(session: Session, participant: Participant) -> None:
    """Advance the row's lock version past ``participant``'s, leaving the object as it is."""
    if not repo.advance_lock_version(session, participant.id, participant.lock_version):
        raise StateConflictError("the session changed at the same time; reload it")


def committed(
    context: ServiceContext, records: SessionRecords, participant: Participant
) -> SessionSnapshot:
    """The session after a committed write that appended to ``records`` and advanced the
    lock version of ``participant`` (as it was read); derived and cached.

    Called only once committed: a failed commit leaves the cache as it was.
    """
    records.participant = repo.with_lock_version(participant, participant.lock_version + 1)
    snapshot = derive_snapshot(context, records.participant, records)
    records.snapshot = snapshot if snapshot.timeless else None
    context.records.put(participant.id, records.participant.lock_version, records)
    return snapshot
