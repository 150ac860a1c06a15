"""Kinesthetic recording through the server: record, stop, and the throw that stores it.

Kinesthetic recording through the server: the dashboard's record and stop, and the throw
that stores what was recorded.

The design and its trade-offs: ``docs/design/services-robot_recording.md``.
"""

from __future__ import annotations

from dataclasses import replace
from typing import Literal

from sqlalchemy.orm import Session

from demoshape.services.context import ServiceContext
from demoshape.station.follow import attend
from demoshape.station.orders import RobotStatus
from demoshape.store.recordings import RecordingStart, last_started, mark_started
from demoshape.study.errors import StateConflictError
from demoshape.study.records import RecordingLost, Throw
from demoshape.study.session import State
from demoshape.study.snapshot import SessionSnapshot


def order(
    context: ServiceContext, snapshot: SessionSnapshot, kind: Literal["start", "stop"]
) -> RobotStatus:
    """Start or stop the kinesthetic recording of ``snapshot``'s session; the robot's status
    after it. :class:`StateConflictError` without a robot, when the session takes no throw,
    or when the robot cannot (unavailable, moving, not answering within the bounded wait)."""
    if snapshot.view.state not in (State.FAMILIARISATION, State.BLOCK):
        raise StateConflictError(
            f"the session is {snapshot.view.state.value}: it takes no demonstration"
        )
    if attend(context.robot, snapshot) is None:  # else the robot serves this session from now on
        raise StateConflictError("no robot is attached to this station")
    participant_id, version = snapshot.participant.id, snapshot.participant.lock_version
    context.robot.order(kind, participant_id, version)
    if kind == "start":
        with context.database.writing() as session:
            mark_started(session, participant_id, RecordingStart(version, context.robot.run))
    status = attend(context.robot, snapshot)
    if status is None:
        raise StateConflictError("the robot was detached meanwhile")
    return status


def finish(context: ServiceContext, participant_id: int) -> None:
    """End ``participant_id``'s recording under way, if any, for the throw about to be stored
    (waits a bounded time; nothing to do without a robot)."""
    context.robot.finish_recording(participant_id)


def with_recording(
    context: ServiceContext, session: Session, participant_id: int, version: int, throw: Throw
) -> tuple[Throw, RecordingLost | None]:
    """``throw`` with the trajectory recorded for the session at ``version``, in the paper's
    layout (30 x 6 joints and hand poses), unless it carries one of its own; else why a
    recording for it was lost (None: nothing was), read in ``session`` when the desk holds
    nothing for it."""
    if throw.joints is not None:
        return throw, None
    held = context.robot.held(participant_id, version)
    if held is None:
        return throw, _restarted(context, session, participant_id, version)
    if held.trajectory is None:
        return throw, held.lost
    return replace(
        throw,
        joints=tuple(tuple(float(v) for v in row) for row in held.trajectory.joints),
        hand_poses=tuple(tuple(float(v) for v in row) for row in held.trajectory.hand),
    ), None


def _restarted(
    context: ServiceContext, session: Session, participant_id: int, version: int
) -> RecordingLost | None:
    """``restarted`` when a recording for the session at ``version`` was started under
    another run of the desk than this one (None: none was, or this run's desk knows of it)."""
    start = last_started(session, participant_id)
    if start is None or start.version != version or start.run == context.robot.run:
        return None
    return RecordingLost.RESTARTED
