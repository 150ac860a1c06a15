"""The kinesthetic recording last started for each session, as the database keeps it.

What a recording holds (its trajectory, or why it broke) lives in the memory of the process
that holds the robot, until the throw stores it; what the database keeps is only that one was
started, for which version of the session and by which server run. A throw at that version
stored by another run can then tell that the memory holding its recording is gone. The two
columns are written in Core, so the participant's lock version, and with it the session's
version, stays as it was: starting a recording is not a write of the session.
"""

from __future__ import annotations

from dataclasses import dataclass

from sqlalchemy import bindparam, select, update
from sqlalchemy.orm import Session

from demoshape.store.models import Participant

_PARTICIPANTS = Participant.metadata.tables[Participant.__tablename__]
_MARK = (
    update(_PARTICIPANTS)
    .where(_PARTICIPANTS.c.id == bindparam("pid"))
    .values(recording_version=bindparam("version"), recording_run=bindparam("run"))
)
_STARTED = select(_PARTICIPANTS.c.recording_version, _PARTICIPANTS.c.recording_run).where(
    _PARTICIPANTS.c.id == bindparam("pid")
)


@dataclass(frozen=True)
class RecordingStart:
    """A recording started for the session at ``version`` by the server run named ``run``."""

    version: int
    run: str


def mark_started(session: Session, participant_id: int, start: RecordingStart) -> None:
    """Keep ``start`` as the participant's last recording started (the session unchanged)."""
    params = {"pid": participant_id, "version": start.version, "run": start.run}
    session.connection().execute(_MARK, params)


def last_started(session: Session, participant_id: int) -> RecordingStart | None:
    """The participant's last recording started, if any was since migration 0014."""
    row = session.connection().execute(_STARTED, {"pid": participant_id}).one_or_none()
    if row is None or row.recording_version is None or row.recording_run is None:
        return None
    return RecordingStart(int(row.recording_version), str(row.recording_run))
