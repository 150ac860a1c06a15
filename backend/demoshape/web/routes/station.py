"""The station's robot, chosen on the dashboard: which robot the server drives.

Attaching connects nothing on the request: the station's own thread connects (and reconnects),
so a robot that does not answer shows as ``unavailable`` and the request returns at once; the
release of the robot attached before (its move stopped, the arm's stiffness restored, the
connection closed) is waited for, off the event loop. Under ``serve --workers K`` the parent
process holds the robot, whichever worker takes the request
(:mod:`demoshape.station.link`).
"""

from __future__ import annotations

from fastapi import APIRouter
from starlette.concurrency import run_in_threadpool

from demoshape.station import attachment
from demoshape.station.desk import AttachedRobot
from demoshape.web.deps import ContextDep, Experimenter, SettingsDep
from demoshape.web.robot_schemas import RobotAddressIn, StationRobotOut
from demoshape.web.routing import ApiRoute

router = APIRouter(
    prefix="/api/station", tags=["station"], dependencies=[Experimenter], route_class=ApiRoute
)


def _out(robot: AttachedRobot) -> StationRobotOut:
    return StationRobotOut.model_validate({"url": robot.url, "state": robot.state})


@router.get("/robot")
async def station_robot(context: ContextDep) -> StationRobotOut:
    """The robot attached to the station (``url`` null: none)."""
    return _out(attachment.attached(context.robot))


@router.put("/robot")
async def attach_robot(
    body: RobotAddressIn, context: ContextDep, settings: SettingsDep
) -> StationRobotOut:
    """Attach the robot at ``url``, replacing (and first releasing) the one attached before;
    the server connects on its own time and the sessions show the robot's state. The robot's
    frame starts where it stands then: attach it at the protocol's natural position.

    A ``tcps`` robot's user and password are the server's ``DEMOSHAPE_ROBOT_USER`` and
    ``DEMOSHAPE_ROBOT_PASSWORD``: an address carrying either is refused (422). They go only to
    ``DEMOSHAPE_ROBOT_URL`` and the addresses of ``DEMOSHAPE_ROBOT_ALLOWED``, over ``tcps``;
    with that list set, another address is refused (422), and without it one is attached
    without them. Under ``serve --workers K`` a process holding the robot that does not
    answer in time makes it 503."""
    attached = await run_in_threadpool(attachment.attach, context.robot, settings, body.url)
    return _out(attached)


@router.delete("/robot")
async def detach_robot(context: ContextDep) -> StationRobotOut:
    """Detach the station's robot (nothing to do without one): its move is stopped, a
    recording under way ends with the arm's stiffness restored, its connection is closed."""
    return _out(await run_in_threadpool(attachment.detach, context.robot))
