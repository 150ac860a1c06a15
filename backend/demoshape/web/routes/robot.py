"""The station's robot for a session: record and stop a kinesthetic demonstration.

Neither is a write of the session: the recording is kept by the station for the session's
next throw, which stores it, so neither takes ``If-Match`` nor advances the version. Each
waits for the robot a bounded time (the station's order wait) off the event loop, and a robot
that cannot answers 409 rather than holding the request.
"""

from __future__ import annotations

from typing import Literal

from fastapi import APIRouter
from starlette.concurrency import run_in_threadpool

from demoshape.services import robot_recording, sessions
from demoshape.services.transactions import run_transaction
from demoshape.web.convert import robot_out
from demoshape.web.deps import ContextDep, Experimenter
from demoshape.web.robot_schemas import RobotOut
from demoshape.web.routes.ids import ParticipantId
from demoshape.web.routing import ApiRoute

router = APIRouter(
    prefix="/api/participants", tags=["sessions"], dependencies=[Experimenter], route_class=ApiRoute
)


async def _order(
    participant_id: int, context: ContextDep, kind: Literal["start", "stop"]
) -> RobotOut:
    snapshot = await run_transaction(context, sessions.session, participant_id)
    status = await run_in_threadpool(robot_recording.order, context, snapshot, kind)
    out = robot_out(status)
    assert out is not None
    return out


@router.post("/{participant_id}/robot/recording")
async def start_recording(participant_id: ParticipantId, context: ContextDep) -> RobotOut:
    """Start the kinesthetic recording: the robot's right arm goes compliant and its joints
    and hand pose are sampled until stop or the next throw.

    409 without a robot, when the session takes no throw (paused, withdrawn, finished), or
    when the robot cannot start (unavailable, moving, not answering within 2 s). Starting a
    recording already under way for the session does nothing."""
    return await _order(participant_id, context, "start")


@router.delete("/{participant_id}/robot/recording")
async def stop_recording(participant_id: ParticipantId, context: ContextDep) -> RobotOut:
    """Stop the recording: the arm's stiffness is restored and the trajectory, resampled to
    the paper's 30 samples, is kept for the session's next throw (``recording: recorded``).

    A write of the session before that throw (a correction, a step) leaves it unused. 409
    without a recording under way or when the robot cannot stop it in time."""
    return await _order(participant_id, context, "stop")
