"""The station's robot, chosen on the dashboard: which robot the server drives.

Attaching connects nothing on the request: the station's own thread connects (and reconnects),
so a robot that does not answer shows as ``unavailable`` and the request returns at once; the
release of the robot attached before (its move stopped, the arm's stiffness restored, the
connection closed) is waited for, off the event loop. A server of several worker processes
refuses: each worker would hold a connection of its own to the one robot.
"""

from __future__ import annotations

from typing import Any

from fastapi import APIRouter, Request
from starlette.concurrency import run_in_threadpool

from demoshape.services import robot_attachment
from demoshape.services.robot_attachment import AttachedRobot
from demoshape.study.errors import StateConflictError
from demoshape.web.deps import ContextDep, Experimenter, SettingsDep
from demoshape.web.robot_schemas import RobotAddressIn, StationRobotOut
from demoshape.web.routing import ApiRoute

router = APIRouter(
    prefix="/api/station", tags=["station"], dependencies=[Experimenter], route_class=ApiRoute
)
_SEVERAL_WORKERS: dict[int | str, dict[str, Any]] = {
    409: {"description": "The server runs several worker processes"}
}


def _out(robot: AttachedRobot) -> StationRobotOut:
    return StationRobotOut.model_validate({"url": robot.url, "state": robot.state})


def _one_process(request: Request) -> None:
    if request.app.state.worker is not None:
        raise StateConflictError(
            "this server runs several worker processes, and one process must hold the "
            "robot's connection: serve the robot's station with --workers 1"
        )


@router.get("/robot")
async def station_robot(context: ContextDep) -> StationRobotOut:
    """The robot attached to the station (``url`` null: none)."""
    return _out(robot_attachment.attached(context))


@router.put("/robot", responses=_SEVERAL_WORKERS)
async def attach_robot(
    body: RobotAddressIn, request: Request, context: ContextDep, settings: SettingsDep
) -> StationRobotOut:
    """Attach the robot at ``url``, replacing (and first releasing) the one attached before;
    the server connects on its own time and the sessions show the robot's state. The robot's
    frame starts where it stands then: attach it at the protocol's natural position.

    A ``tcps`` robot's user and password are the server's ``DEMOSHAPE_ROBOT_USER`` and
    ``DEMOSHAPE_ROBOT_PASSWORD``: an address carrying either is refused (422). 409 when the
    server runs several worker processes."""
    _one_process(request)
    attached = await run_in_threadpool(robot_attachment.attach, context, settings, body.url)
    return _out(attached)


@router.delete("/robot", responses=_SEVERAL_WORKERS)
async def detach_robot(request: Request, context: ContextDep) -> StationRobotOut:
    """Detach the station's robot (nothing to do without one): its move is stopped, a
    recording under way ends with the arm's stiffness restored, its connection is closed."""
    _one_process(request)
    return _out(await run_in_threadpool(robot_attachment.detach, context))
