"""The station's robot, chosen on the dashboard: which robot the server drives.

Attaching connects nothing on the request: the station's own thread connects (and reconnects),
so a robot that does not answer shows as ``unavailable`` and the request returns at once; the
release of the robot attached before (its move stopped, the arm's stiffness restored, the
connection closed) is waited for, off the event loop. Under ``serve --workers K`` the parent
process holds the robot, whichever worker takes the request
(:mod:`demoshape.station.link`).
"""

from __future__ import annotations

from typing import Annotated

from fastapi import APIRouter
from pydantic import BaseModel, Field
from starlette.concurrency import run_in_threadpool

from demoshape.robot.adapter import RobotState
from demoshape.station import attachment
from demoshape.station.attachment import ADDRESS_PATTERN
from demoshape.station.desk import AttachedRobot
from demoshape.web.deps import ContextDep, Experimenter, SettingsDep
from demoshape.web.json_types import inline_enum
from demoshape.web.routing import ApiRoute


class RobotAddressIn(BaseModel):
    """The robot to attach to the station: its address only (a ``tcps`` robot's user and
    password are the server's settings, never sent)."""

    url: str = Field(
        min_length=1,
        max_length=300,
        description="``tcp://HOST:PORT`` (NAOqi 2.5, port 9559) or ``tcps://HOST:PORT`` "
        "(NAOqi 2.9, port 9503), without a user or password.",
        examples=["tcp://192.0.2.10:9559"],
        json_schema_extra={"pattern": ADDRESS_PATTERN},
    )


class StationRobotOut(BaseModel):
    """The robot attached to the station (the server's one process holds its connection)."""

    url: str | None = Field(description="Its address (null: no robot attached).")
    state: Annotated[str, inline_enum(RobotState)] | None = Field(
        description="What the adapter last saw (null: no robot attached)."
    )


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
