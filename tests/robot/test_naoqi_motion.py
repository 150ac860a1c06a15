"""The NAOqi adapter moving the simulated Pepper's base, over qi, in simulated time."""

from __future__ import annotations

import math
import threading
from collections.abc import Iterator

import pytest

from demoshape.robot.adapter import (
    MoveFailedError,
    MoveRefusedError,
    RobotBusyError,
    RobotState,
    TravelLimits,
)
from demoshape.robot.naoqi import NaoqiRobot
from demoshape.sim.naoqi.motion import BASE_SPEED_M_S
from support.simulated_robot import SimulatedRobot, move_under_way, wait_for


@pytest.fixture
def adapter(robot: SimulatedRobot) -> Iterator[NaoqiRobot]:
    """An adapter connected to the module's robot; its frame starts where the robot stands."""
    connected = NaoqiRobot(robot.url, limits=TravelLimits(-0.5, 0.5, -0.1, 0.1), move_timeout_s=20)
    connected.connect()
    yield connected
    connected.disconnect()


def test_the_frame_is_where_the_robot_stood_when_the_adapter_connected(
    robot: SimulatedRobot, adapter: NaoqiRobot
) -> None:
    here = adapter.base_position()
    assert (here.x, here.y, here.theta) == pytest.approx((0.0, 0.0, 0.0), abs=1e-6)
    start = robot.motion.getRobotPosition(True)

    reached = robot.run_while_advancing(lambda: adapter.move_base(0.4, 0.05))

    assert reached.distance_to(0.4, 0.05) <= 0.01
    assert reached.theta == pytest.approx(0.0, abs=1e-6)
    # In the robot's odometry the move went along its heading when the adapter connected.
    x, y, theta = robot.motion.getRobotPosition(True)
    c, s = math.cos(start[2]), math.sin(start[2])
    assert (x, y) == pytest.approx(
        (start[0] + 0.4 * c - 0.05 * s, start[1] + 0.4 * s + 0.05 * c), abs=1e-5
    )
    assert theta == pytest.approx(start[2], abs=1e-6)
    assert adapter.state == RobotState.CONNECTED


def test_a_move_takes_time_at_the_speed_limit_and_shows_as_moving(
    robot: SimulatedRobot, adapter: NaoqiRobot
) -> None:
    start = adapter.base_position()
    target = 0.35 if start.x < 0 else -0.35
    distance = abs(target - start.x)
    done = threading.Event()
    worker = threading.Thread(target=lambda: (adapter.move_base(target), done.set()), daemon=True)
    worker.start()
    wait_for(lambda: adapter.state == RobotState.MOVING and robot.motion.moveIsActive())
    robot.test.advance(0.5 * distance / BASE_SPEED_M_S)
    halfway = adapter.base_position()
    assert abs(halfway.x - start.x) == pytest.approx(distance / 2, abs=1e-4)
    assert not done.is_set() and adapter.state == RobotState.MOVING
    with pytest.raises(RobotBusyError):
        adapter.move_base(0.0)
    robot.test.advance(distance / BASE_SPEED_M_S)
    worker.join(10)
    assert done.is_set() and adapter.state == RobotState.CONNECTED
    assert adapter.base_position().distance_to(target, 0.0) <= 0.01


@pytest.mark.parametrize(
    ("x", "y"), [(0.51, 0.0), (-0.6, 0.0), (0.0, 0.2), (math.nan, 0.0), (math.inf, 0.0)]
)
def test_a_position_outside_the_travel_limits_moves_nothing(
    robot: SimulatedRobot, adapter: NaoqiRobot, x: float, y: float
) -> None:
    before = robot.motion.getRobotPosition(True)
    with pytest.raises(MoveRefusedError):
        adapter.move_base(x, y)
    assert robot.motion.getRobotPosition(True) == before
    assert adapter.state == RobotState.CONNECTED


def test_a_move_that_does_not_arrive_in_time_is_stopped(robot: SimulatedRobot) -> None:
    adapter = NaoqiRobot(robot.url, move_timeout_s=0.2)
    adapter.connect()
    try:
        stops = robot.test.stops()
        before = robot.motion.getRobotPosition(True)
        with pytest.raises(MoveFailedError, match="did not arrive"):
            adapter.move_base(0.3)  # the stepped clock never moves: the robot cannot arrive
        assert robot.test.stops() == stops + 1
        robot.test.advance(10.0)  # stopped: time passing moves it no further
        assert robot.motion.getRobotPosition(True) == pytest.approx(before, abs=1e-6)
        assert adapter.state == RobotState.CONNECTED
    finally:
        adapter.disconnect()


def test_a_move_stopped_on_the_robot_fails_and_is_stopped_again(
    robot: SimulatedRobot, adapter: NaoqiRobot
) -> None:
    worker, outcome = move_under_way(lambda: adapter.move_base(0.45), robot, MoveFailedError)
    robot.test.advance(0.1)
    stops = robot.test.stops()
    robot.motion.stopMove()  # as the robot's own safety stop would
    worker.join(10)
    assert outcome and "stopped" in str(outcome[0])
    assert robot.test.stops() == stops + 2
    assert adapter.state == RobotState.CONNECTED


def test_two_moves_at_once_one_is_refused_as_busy(
    robot: SimulatedRobot, adapter: NaoqiRobot
) -> None:
    barrier = threading.Barrier(2)
    outcomes: list[str] = []

    def move(x: float) -> None:
        barrier.wait()
        try:
            adapter.move_base(x)
            outcomes.append("moved")
        except RobotBusyError:
            outcomes.append("busy")

    workers = [threading.Thread(target=move, args=(x,), daemon=True) for x in (0.1, -0.1)]
    for worker in workers:
        worker.start()
    wait_for(lambda: "busy" in outcomes)
    while workers[0].is_alive() or workers[1].is_alive():
        robot.test.advance(0.5)
        workers[0].join(0.01)
        workers[1].join(0.01)
    assert sorted(outcomes) == ["busy", "moved"]
    assert adapter.state == RobotState.CONNECTED


def test_the_limits_a_move_is_given_let_it_go_sideways_within_them_and_only_there(
    robot: SimulatedRobot, adapter: NaoqiRobot
) -> None:
    sideways = TravelLimits(-0.5, 0.5, y_min=-0.3, y_max=0.2)  # beyond the adapter's own 0.1
    reached = robot.run_while_advancing(lambda: adapter.move_base(0.1, -0.25, sideways))
    assert abs(reached.x - 0.1) <= 0.01 and abs(reached.y + 0.25) <= 0.01
    before = robot.motion.getRobotPosition(True)
    for y in (0.25, -0.31):
        with pytest.raises(MoveRefusedError, match="sideways"):
            adapter.move_base(0.1, y, sideways)
    assert robot.motion.getRobotPosition(True) == before
    back = robot.run_while_advancing(lambda: adapter.move_base(0.0, 0.0))
    assert back.distance_to(0.0, 0.0) <= 0.01
