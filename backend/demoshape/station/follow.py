"""A session's instruction as the station's robot follows it, and what a throw says of it.

The adapter's frame starts where the robot stood when it first connected, which is the
protocol's natural position: ``natural_base_x`` and, over two features, ``natural_base_y``
(0 without one). The instruction's base position, relative to that, is the robot's goal, and
the protocol's travel limits, relative to it too, are what the adapter enforces. A protocol
over one feature keeps the robot on its x axis (y = 0, no sideways travel); the price of
holding it there, rather than letting y be, is that a robot pushed sideways by hand is moved
back onto the axis by the next instruction.
"""

from __future__ import annotations

from demoshape.robot.adapter import TravelLimits
from demoshape.station.desk import Attendance, RobotDesk
from demoshape.station.orders import Goal, RobotStatus, Spot
from demoshape.study.protocol_parts import Geometry
from demoshape.study.records import MovedBy
from demoshape.study.session import State
from demoshape.study.snapshot import SessionSnapshot


def origin(geometry: Geometry) -> Spot:
    """Where the adapter's frame starts in the room: the protocol's natural position."""
    return Spot(geometry.natural_base_x, geometry.base_y)


def limits(geometry: Geometry) -> TravelLimits:
    """The protocol's travel limits in the adapter's frame (none sideways over one feature)."""
    start = origin(geometry)
    sideways = geometry.y_limits() or (start.y, start.y)
    return TravelLimits(
        x_min=geometry.travel_min - start.x,
        x_max=geometry.travel_max - start.x,
        y_min=sideways[0] - start.y,
        y_max=sideways[1] - start.y,
    )


def goal(snapshot: SessionSnapshot) -> Goal | None:
    """The instruction's base position in the adapter's frame (None: nothing to move to, as
    in a paused, withdrawn or finished session)."""
    instruction = snapshot.instruction
    geometry = snapshot.view.protocol.geometry
    if instruction.base_position_m is None or not takes_throws(snapshot):
        return None
    y = geometry.base_y if instruction.base_position_y_m is None else instruction.base_position_y_m
    spot = Spot(instruction.base_position_m, y).minus(origin(geometry))
    return Goal(spot, limits(geometry))


def takes_throws(snapshot: SessionSnapshot) -> bool:
    """Whether the session is in a step that takes throws (familiarisation or a block)."""
    return snapshot.view.state in (State.FAMILIARISATION, State.BLOCK)


def attend(desk: RobotDesk, snapshot: SessionSnapshot) -> RobotStatus | None:
    """Give the session's instruction to the station's robot, if one is attached, and the
    robot's status for that session (None without a robot). Never waits for the robot."""
    geometry = snapshot.view.protocol.geometry
    session = Attendance(
        participant_id=snapshot.participant.id,
        version=snapshot.participant.lock_version,
        goal=goal(snapshot),
        active=takes_throws(snapshot),
        origin=origin(geometry),
        lateral=geometry.y_limits() is not None,
    )
    return desk.attend(session)


def moved_by(
    desk: RobotDesk,
    participant_id: int,
    position: tuple[float, float | None],
    geometry: Geometry,
    manual: bool,
) -> MovedBy:
    """How the robot got to ``position`` (x, y in the room; y None over one feature) for a
    throw submitted now: by hand when the experimenter says so, by itself when it reported
    arriving there, else unconfirmed."""
    if manual:
        return MovedBy.MANUAL
    x, y = position
    spot = Spot(x, geometry.base_y if y is None else y).minus(origin(geometry))
    if desk.arrived_at(participant_id, spot):
        return MovedBy.ROBOT
    return MovedBy.UNCONFIRMED
