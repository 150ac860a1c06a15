"""Reading sessions: one participant's, a study's participants', a throw's joint trajectory."""

from __future__ import annotations

from dataclasses import dataclass

from demoshape.services.context import ServiceContext
from demoshape.services.lookups import find_participant, find_study
from demoshape.services.session_state import cached_snapshot, cached_snapshots
from demoshape.store import repositories as repo
from demoshape.study.shapes import DemographicsRecord
from demoshape.study.snapshot import SessionSnapshot


@dataclass(frozen=True)
class ParticipantDetail:
    """A participant's session and the demographics typed at enrolment (``None``: none)."""

    snapshot: SessionSnapshot
    demographics: DemographicsRecord | None


def session(context: ServiceContext, participant_id: int) -> SessionSnapshot:
    """The participant's session state and the instruction in effect."""
    with context.database.reading() as db:
        return cached_snapshot(context, db, find_participant(db, participant_id))


def participant(context: ServiceContext, participant_id: int) -> ParticipantDetail:
    """The participant's session and their demographics, read together."""
    with context.database.reading() as db:
        snapshot = cached_snapshot(context, db, find_participant(db, participant_id))
        return ParticipantDetail(snapshot, repo.demographics(db, participant_id))


def participants(context: ServiceContext, study_id: int) -> list[SessionSnapshot]:
    """The study's participants with their sessions, in enrolment order."""
    with context.database.reading() as db:
        find_study(db, study_id)
        return cached_snapshots(context, db, repo.participants(db, study_id))


def joints(context: ServiceContext, demonstration_id: int) -> tuple[tuple[float, ...], ...] | None:
    """A demonstration's stored joint trajectory (a deferred column, so read on its own)."""
    with context.database.reading() as db:
        rows = repo.demonstration_joints(db, demonstration_id)
    return None if rows is None else tuple(tuple(float(v) for v in row) for row in rows)
