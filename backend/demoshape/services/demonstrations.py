"""Throws: record one in the current step, or void one with a reason and re-enter it.

Nothing is overwritten: a correction marks the original void and stores the re-entry as a
new row that points at it; a throw that re-enters a refused entry closes that refusal in the
same transaction.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

from demoshape.services import refused_entries
from demoshape.services.context import ServiceContext
from demoshape.services.lookups import find_participant
from demoshape.services.robot_recording import with_recording
from demoshape.services.session_state import (
    advance,
    checked,
    committed,
    current,
    read_records,
    records_for_write,
)
from demoshape.station.follow import moved_by
from demoshape.store import repositories as repo
from demoshape.store.models import Demonstration
from demoshape.store.rows import demonstration_row
from demoshape.study.entries import replacement_entry, throw_entry
from demoshape.study.errors import InvalidInputError, NotFoundError
from demoshape.study.queue import QueuedAfter, check_queued
from demoshape.study.records import Throw
from demoshape.study.session import check_correctable
from demoshape.study.shapes import DemonstrationRecord
from demoshape.study.snapshot import SessionSnapshot


@dataclass(frozen=True)
class Recorded:
    """A stored demonstration and the session after it; ``replayed`` for a retried key."""

    demonstration: DemonstrationRecord
    snapshot: SessionSnapshot
    replayed: bool = False


def record(
    context: ServiceContext,
    participant_id: int,
    throw: Throw,
    key: str | None = None,
    expected_version: int | None = None,
    resolves: int | None = None,
    manual: bool = False,
    queued: QueuedAfter | None = None,
) -> Recorded:
    """Store a throw in the current familiarisation step or block.

    With an idempotency ``key`` already used for this participant, nothing is stored and
    the original demonstration is returned (``replayed``) if the content is the same.
    A throw sent from a station's queue (``queued``) is refused unless the throw queued
    before it was stored (:func:`~demoshape.study.queue.check_queued`), after the replay
    check and before the version's. Given ``expected_version``, a session that has moved on
    since is refused (:class:`StaleVersionError`), after the replay check: a retry is not a
    stale write. ``resolves`` names the participant's open refused entry this throw
    re-enters: it is closed with the throw, or the throw is refused (404, 409) and nothing
    is stored; re-entered in another step than it was typed under, the throw says which.
    The throw stores how the robot got there (:func:`~demoshape.station.follow.moved_by`;
    ``manual``: the experimenter moved it by hand) and, carrying no trajectory of its own,
    the one the station's robot recorded for it, or why a recording for it broke
    (:func:`robot_recording.with_recording`).
    """
    with context.database.writing() as session:
        records = records_for_write(context, session, participant_id)
        earlier = _replayed(records.demonstrations, key, throw)
        if earlier is not None:
            return Recorded(earlier, current(context, records), True)
        if queued is not None:
            check_queued(queued, records.demonstrations)
        # The robot recorded for the session at its lock version as it was attended.
        version = records.participant.lock_version
        snapshot = checked(context, session, records, expected_version)
        participant = records.participant
        refusal = None
        if resolves is not None:
            refusal = refused_entries.check_resolvable(session, participant.id, resolves)
        recorded, lost = with_recording(context, session, participant.id, version, throw)
        entry = throw_entry(snapshot, recorded)
        placed = (entry.robot_base_position_m, entry.robot_base_position_y_m)
        geometry = snapshot.view.protocol.geometry
        how = moved_by(context.robot, participant.id, placed, geometry, manual)
        typed_in = None if refusal is None else refused_entries.other_step(refusal, entry.step)
        entry = replace(
            entry, robot_moved_by=how, recording_lost=lost, re_entered_from_step_index=typed_in
        )
        demo = demonstration_row(
            participant.id, entry, context.clock(), key, request_sha256=throw.fingerprint()
        )
        repo.insert_new(session, demo)
        if resolves is not None:
            refused_entries.resolve(session, resolves, demo.id, demo.created_at)
        advance(session, participant)
    records.demonstrations.append(demo)
    return Recorded(demo, committed(context, records, participant))


def _replayed(stored: list[Demonstration], key: str | None, throw: Throw) -> Demonstration | None:
    """The demonstration stored earlier under ``key``, when this is a retry of it."""
    if key is None:
        return None
    earlier = next((d for d in stored if d.idempotency_key == key), None)
    if earlier is not None and earlier.request_sha256 != throw.fingerprint():
        raise InvalidInputError("Idempotency-Key", "this key was used for a different submission")
    return earlier


def correct(
    context: ServiceContext,
    participant_id: int,
    demonstration_id: int,
    reason: str,
    throw: Throw | None,
    expected_version: int | None = None,
) -> Recorded:
    """Void a demonstration with a reason and, given a throw, re-enter it in its place.

    Only demonstrations of the latest step with entries can be corrected.
    """
    if not reason.strip():
        raise InvalidInputError("reason", "a correction needs a reason")
    with context.database.writing() as session:
        records = read_records(session, find_participant(session, participant_id, lock=True))
        original = check_correctable(
            current(context, records).view, demonstration_id, records.answered
        )
        if original is None:
            raise NotFoundError(
                f"participant {participant_id} has no demonstration {demonstration_id}"
            )
        # After the state's refusals: a precondition is ignored when the request would fail
        # without it (RFC 9110, 13.2.1).
        view = checked(context, session, records, expected_version).view
        participant = records.participant
        entry = None if throw is None else replacement_entry(view, original, throw)
        now = context.clock()
        original.voided_at = now
        original.void_reason = reason.strip()
        stored = original
        if entry is not None:
            stored = demonstration_row(participant.id, entry, now, replaces_id=original.id)
            repo.insert_new(session, stored)
        advance(session, participant)
        session.flush()
        after = repo.with_lock_version(participant, participant.lock_version + 1)
        return Recorded(stored, current(context, read_records(session, after)))
