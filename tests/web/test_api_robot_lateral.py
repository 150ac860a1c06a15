"""The station's robot over two features: each instruction's (x, y) moves the simulated Pepper
(a separate ``demoshape robot simulate`` process, over qi) sideways as well as forward, within
the protocol's travel limits in both, and the session shows the robot's y beside its x."""

from __future__ import annotations

import math

import pytest

from demoshape.client import ApiClient
from demoshape.robot.adapter import TravelLimits
from demoshape.station.follow import limits
from demoshape.study.protocol import paper_ballthrow, paper_ballthrow_2d
from support.api import START_POSE
from support.robot_station import Body, session_when
from support.simulated_robot import SimulatedRobot
from support.two_features import in_active_block


def _arrived_in_x_and_y(body: Body) -> bool:
    robot, instruction = body["robot"], body["next"]
    return (
        robot is not None
        and robot["state"] == "arrived"
        and abs(robot["base_position_m"] - instruction["base_position_m"]) <= 0.01
        and abs(robot["base_position_y_m"] - instruction["base_position_y_m"]) <= 0.01
    )


def _odometry(x: float, y: float) -> tuple[float, float]:
    """Where (x, y) of the station's frame is in the robot's odometry: the frame starts at the
    robot's start pose and faces its heading then."""
    ox, oy, heading = START_POSE
    c, s = math.cos(heading), math.sin(heading)
    return ox + c * x - s * y, oy + s * x + c * y


def test_the_robot_arrives_at_each_instructed_x_and_y(
    station: ApiClient, simulated: SimulatedRobot
) -> None:
    api = station
    pid = in_active_block(api)[1]
    goals = []
    for k in range(4):  # the block: one throw a cell
        shown = session_when(lambda: api.session(pid), _arrived_in_x_and_y, simulated)
        step = shown["next"]
        goal = (step["base_position_m"], step["base_position_y_m"])
        goals.append(goal)
        x, y, theta = simulated.motion.getRobotPosition(True)
        assert (x, y) == pytest.approx(_odometry(*goal), abs=0.01)
        assert theta == pytest.approx(START_POSE[2], abs=1e-3)  # it still faces +x
        throw = {
            "landing_distance_m": step["robot_to_target_m"],
            "lateral_offset_m": step["robot_to_target_y_m"],
        }
        answer = api.raw.submit_demonstration(pid, throw, idempotency_key=f"cell-{k}")
        assert answer.status_code == 201, answer.text
        assert answer.json()["demonstration"]["robot_moved_by"] == "robot"
    assert {y for _, y in goals} == {-0.1, 0.1}  # it went to both sides of the throw line


def _bounds(travel: TravelLimits) -> tuple[float, float, float, float]:
    return travel.x_min, travel.x_max, travel.y_min, travel.y_max


def test_the_travel_limits_the_adapter_enforces_are_the_protocols_in_its_frame() -> None:
    flat = paper_ballthrow().geometry.model_copy(update={"natural_base_x": 0.2})
    assert _bounds(limits(flat)) == pytest.approx((-0.7, 0.3, 0.0, 0.0))  # no sideways travel
    lateral = paper_ballthrow_2d().geometry.model_copy(
        update={"natural_base_y": 0.1, "travel_min_y": -0.3, "travel_max_y": 0.4}
    )
    assert _bounds(limits(lateral)) == pytest.approx((-0.5, 0.5, -0.4, 0.3))
