"""Kinesthetic recording, playback, speech and postures through the adapter, over qi."""

from __future__ import annotations

from collections.abc import Iterator

import numpy as np
import pytest
from numpy.typing import NDArray

from demoshape.robot.adapter import RECORDING_PERIOD_S, RobotBusyError, RobotError, RobotState
from demoshape.robot.naoqi import NaoqiRobot
from demoshape.sim.kinematics import hand_trajectory
from support.simulated_robot import SimulatedRobot, StepPacer

DURATION_S = 29 * RECORDING_PERIOD_S


def throw() -> NDArray[np.float64]:
    """A (30, 6) joint trajectory within the joint limits: the shoulder swings forward."""
    q = np.tile(np.array([-1.2, -0.3, 1.2, 0.9, 0.1, 0.6]), (30, 1))
    q[:, 0] = np.linspace(-1.2, 0.4, 30) ** 1
    q[:, 3] = np.linspace(0.9, 0.2, 30)
    return q


@pytest.fixture
def pacer() -> StepPacer:
    """Recording samples taken only when the test steps."""
    return StepPacer(RECORDING_PERIOD_S)


@pytest.fixture
def adapter(robot: SimulatedRobot, pacer: StepPacer) -> Iterator[NaoqiRobot]:
    """A connected adapter whose recordings the test paces."""
    connected = NaoqiRobot(robot.url, pacer=pacer)
    connected.connect()
    yield connected
    connected.disconnect()


def test_a_recording_samples_the_compliant_arm_and_restores_its_stiffness(
    robot: SimulatedRobot, adapter: NaoqiRobot, pacer: StepPacer
) -> None:
    robot.motion.setStiffnesses("RArm", 0.7)
    adapter.start_recording()
    assert adapter.state == RobotState.RECORDING
    assert robot.motion.getStiffnesses("RArm") == [0.0] * 6
    teacher = throw()
    robot.test.teach(teacher.tolist(), DURATION_S)
    for _ in range(30):
        pacer.step()
        robot.test.advance(DURATION_S / 29)
    with pytest.raises(RobotBusyError):
        adapter.move_base(0.1)

    recorded = adapter.stop_recording()

    assert recorded.joints.shape == (30, 6) and recorded.hand.shape == (30, 6)
    np.testing.assert_allclose(recorded.joints, teacher, atol=1e-6)
    np.testing.assert_allclose(recorded.hand, hand_trajectory(teacher), atol=1e-5)
    assert robot.motion.getStiffnesses("RArm") == pytest.approx([0.7] * 6)
    assert adapter.state == RobotState.CONNECTED


def test_a_recording_is_resampled_to_thirty_samples(
    robot: SimulatedRobot, adapter: NaoqiRobot, pacer: StepPacer
) -> None:
    adapter.start_recording()
    teacher = throw()
    robot.test.teach(teacher.tolist(), DURATION_S)
    for _ in range(59):  # twice the rate: 59 samples over the throw
        pacer.step()
        robot.test.advance(DURATION_S / 58)

    recorded = adapter.stop_recording()

    np.testing.assert_allclose(recorded.joints, teacher, atol=1e-6)


def test_a_stiff_arm_cannot_be_taught(robot: SimulatedRobot, adapter: NaoqiRobot) -> None:
    robot.motion.setStiffnesses("RArm", 1.0)
    with pytest.raises(RuntimeError, match="stiff"):
        robot.test.teach(throw().tolist(), DURATION_S)


def test_disconnecting_mid_recording_restores_the_stiffness(robot: SimulatedRobot) -> None:
    adapter = NaoqiRobot(robot.url, pacer=StepPacer(RECORDING_PERIOD_S))
    adapter.connect()
    robot.motion.setStiffnesses("RArm", 1.0)
    adapter.start_recording()
    adapter.disconnect()
    assert robot.motion.getStiffnesses("RArm") == [1.0] * 6
    assert adapter.state == RobotState.DISCONNECTED


def test_stopping_without_a_recording_is_an_error(adapter: NaoqiRobot) -> None:
    with pytest.raises(RobotError, match="no recording"):
        adapter.stop_recording()


def test_play_moves_the_arm_through_the_trajectory(
    robot: SimulatedRobot, adapter: NaoqiRobot
) -> None:
    policy = throw()
    robot.run_while_advancing(lambda: adapter.play(policy, duration_s=DURATION_S), step_s=0.05)
    assert robot.motion.getAngles("RArm", True) == pytest.approx(policy[-1].tolist(), abs=1e-6)
    assert robot.motion.getStiffnesses("RArm") == [1.0] * 6
    assert adapter.state == RobotState.CONNECTED


@pytest.mark.parametrize(
    "trajectory", [np.zeros((1, 6)), np.zeros((30, 5)), np.full((30, 6), np.nan)]
)
def test_play_refuses_a_malformed_trajectory(
    adapter: NaoqiRobot, trajectory: NDArray[np.float64]
) -> None:
    with pytest.raises(ValueError, match="trajectory"):
        adapter.play(trajectory)


def test_say_and_postures(robot: SimulatedRobot, adapter: NaoqiRobot) -> None:
    adapter.say("Please throw the ball again.")
    assert robot.test.spoken()[-1] == "Please throw the ball again."
    robot.run_while_advancing(lambda: adapter.go_to_posture("StandZero"))
    assert robot.session.service("ALRobotPosture").getPosture() == "StandZero"
    with pytest.raises(RobotError, match="Sit"):
        adapter.go_to_posture("Sit")
    with pytest.raises(ValueError):
        adapter.say("  ")
