"""The simulated Pepper as NAOqi's services over qi, plus one test-only service.

ALMotion, ALTextToSpeech and ALRobotPosture keep NAOqi's method names, argument order and
types (NAOqi's ``ALValue`` arguments are qi dynamic values here). A call that takes time on a
robot (moveTo, angleInterpolation, goToPosture) answers with a future that a thread of the
simulation completes, so it never holds one of qi's worker threads while simulated time
passes.

``DemoshapeSimulation`` is not NAOqi's: it is the test hook. ``advance(seconds)`` moves a
stepped clock; ``teach(trajectory, duration_s)`` makes the right arm, if compliant, follow a
(n, 6) joint trajectory in the paper's columns over ``duration_s`` simulated seconds, as a
teacher's hand would (any teacher: the simulation only replays joint values); ``spoken()``,
``stops()``, ``angle_reads()`` and ``now()`` report what happened; ``lastThrowLanding(task)``
is where the ball of the last angleInterpolation would have landed (:mod:`.sim_throw`), so a
test can type the landing an experimenter would have measured.
"""

from __future__ import annotations

import threading
from collections.abc import Callable
from typing import Any

import numpy as np
import qi

from demoshape.core.trajectory import TRAJECTORY_JOINTS
from demoshape.robot.qi_runtime import qi_method
from demoshape.sim.naoqi.motion import ArmMotion
from demoshape.sim.naoqi.pepper import POSTURE_SECONDS, POSTURES, SimPepper, joint_names
from demoshape.sim.naoqi.throw import played_landing

FloatList = qi.List(qi.Float)


def _later(work: Callable[[], Any]) -> Any:
    """A qi future of ``work()`` run on a thread of its own (an error becomes the future's)."""
    promise = qi.Promise()

    def run() -> None:
        try:
            promise.setValue(work())
        except Exception as exc:  # the caller receives it as the call's error
            promise.setError(f"{type(exc).__name__}: {exc}")

    threading.Thread(target=run, daemon=True).start()
    return promise.future()


def _per_joint(values: Any, count: int) -> list[float]:
    """A stiffness argument (one number or one per joint) as one number per joint."""
    listed = [values] * count if isinstance(values, int | float) else list(values)
    if len(listed) != count:
        raise ValueError("give one stiffness, or one per joint")
    return [min(1.0, max(0.0, float(v))) for v in listed]


class ALMotion:
    """The base and the right arm of NAOqi's ALMotion."""

    def __init__(self, robot: SimPepper) -> None:
        self._robot = robot

    @qi_method("moveTo", qi.Bool, (qi.Float, qi.Float, qi.Float))
    def move_to(self, x: float, y: float, theta: float) -> Any:
        """Move by (x, y, theta) in FRAME_ROBOT; True on arrival, False when stopped."""
        move = self._robot.start_move(x, y, theta)
        return _later(lambda: self._robot.wait_base(move))

    @qi_method("stopMove", qi.Void, ())
    def stop_move(self) -> None:
        """Stop the base where it is."""
        self._robot.stop()

    @qi_method("moveIsActive", qi.Bool, ())
    def move_is_active(self) -> bool:
        """Whether the base is moving."""
        return self._robot.moving()

    @qi_method("getRobotPosition", FloatList, (qi.Bool,))
    def get_robot_position(self, use_sensors: bool) -> list[float]:
        """The base's odometry pose (x, y, theta) in FRAME_WORLD."""
        return [float(v) for v in self._robot.pose()]

    @qi_method("getAngles", FloatList, (qi.Dynamic, qi.Bool))
    def get_angles(self, names: Any, use_sensors: bool) -> list[float]:
        """The angles of joints or of the RArm chain."""
        self._robot.angle_reads += 1
        arm = self._robot.arm()
        return [float(arm[TRAJECTORY_JOINTS.index(j)]) for j in joint_names(names)]

    @qi_method("getPosition", FloatList, (qi.String, qi.Int32, qi.Bool))
    def get_position(self, name: str, frame: int, use_sensors: bool) -> list[float]:
        """The RArm effector's pose (x, y, z, wx, wy, wz) in FRAME_ROBOT."""
        if name != "RArm":
            raise ValueError("the simulated robot knows the RArm effector only")
        return [float(v) for v in self._robot.hand_pose(frame)]

    @qi_method("setStiffnesses", qi.Void, (qi.Dynamic, qi.Dynamic))
    def set_stiffnesses(self, names: Any, stiffnesses: Any) -> None:
        """Set the stiffness of joints or of the RArm chain (0..1)."""
        joints = joint_names(names)
        self._robot.stiffness.update(zip(joints, _per_joint(stiffnesses, len(joints)), strict=True))

    @qi_method("getStiffnesses", FloatList, (qi.Dynamic,))
    def get_stiffnesses(self, names: Any) -> list[float]:
        """The stiffness of joints or of the RArm chain."""
        return [self._robot.stiffness[j] for j in joint_names(names)]

    @qi_method("angleInterpolation", qi.Void, (qi.Dynamic, qi.Dynamic, qi.Dynamic, qi.Bool))
    def angle_interpolation(self, names: Any, angles: Any, times: Any, is_absolute: bool) -> Any:
        """Move joints through keyframes at the given times (absolute angles only)."""
        if not is_absolute:
            raise ValueError("the simulated robot interpolates absolute angles only")
        joints = joint_names(names)
        if isinstance(names, str) and len(joints) == 1:
            angles, times = [angles], [times]
        robot = self._robot
        started = robot.start_interpolation(robot.interpolation(joints, list(angles), list(times)))

        def wait() -> None:
            robot.wait_arm(started)

        return _later(wait)


class ALTextToSpeech:
    """NAOqi's ALTextToSpeech: what is said is kept for the test service."""

    def __init__(self, robot: SimPepper) -> None:
        self._robot = robot

    @qi_method("say", qi.Void, (qi.String,))
    def say(self, text: str) -> None:
        """Say ``text``."""
        self._robot.spoken.append(text)


class ALRobotPosture:
    """NAOqi's ALRobotPosture for the postures of :data:`POSTURES`."""

    def __init__(self, robot: SimPepper) -> None:
        self._robot = robot

    @qi_method("goToPosture", qi.Bool, (qi.String, qi.Float))
    def go_to_posture(self, name: str, max_speed_fraction: float) -> Any:
        """Go to a posture in about a second; False for a posture it does not know."""
        if name not in POSTURES or not 0 < max_speed_fraction <= 1:
            return False
        robot = self._robot
        now = robot.clock.now()
        seconds = POSTURE_SECONDS / max_speed_fraction
        motion = ArmMotion(
            np.array([now, now + seconds]), np.stack([robot.arm(), np.array(POSTURES[name])])
        )

        started = robot.start_arm(motion)

        def go() -> bool:
            arrived = robot.wait_arm(started)
            if arrived:
                robot.posture = name
            return arrived

        return _later(go)

    @qi_method("getPosture", qi.String, ())
    def get_posture(self) -> str:
        """The posture last reached."""
        return self._robot.posture


class DemoshapeSimulation:
    """The test hook (not a NAOqi service): the clock, the teacher's hand and what happened."""

    def __init__(self, robot: SimPepper) -> None:
        self._robot = robot

    @qi_method("advance", qi.Double, (qi.Double,))
    def advance(self, seconds: float) -> float:
        """Move a stepped clock forward; the new simulated time."""
        return self._robot.clock.advance(seconds)

    @qi_method("now", qi.Double, ())
    def now(self) -> float:
        """Simulated seconds since the robot started."""
        return self._robot.clock.now()

    @qi_method("teach", qi.Void, (qi.List(FloatList), qi.Double))
    def teach(self, trajectory: list[list[float]], duration_s: float) -> None:
        """Move the compliant right arm through ``trajectory`` (n x 6) from now on."""
        robot = self._robot
        if any(robot.stiffness[j] > 0 for j in TRAJECTORY_JOINTS):
            raise ValueError("the arm is stiff: a teacher cannot move it")
        values = np.asarray(trajectory, dtype=np.float64)
        if (
            values.ndim != 2
            or values.shape[1] != len(TRAJECTORY_JOINTS)
            or len(values) < 2
            or not duration_s > 0
        ):
            raise ValueError("teach takes at least two rows of six joint values and a duration")
        now = robot.clock.now()
        motion = ArmMotion(now + np.linspace(0.0, duration_s, len(values)), values)
        robot.start_arm(motion)

    @qi_method("spoken", qi.List(qi.String), ())
    def spoken(self) -> list[str]:
        """Everything said so far."""
        return list(self._robot.spoken)

    @qi_method("stops", qi.Int32, ())
    def stops(self) -> int:
        """How many times stopMove was called."""
        return self._robot.stops

    @qi_method("angle_reads", qi.Int32, ())
    def angle_reads(self) -> int:
        """How many times getAngles was called (a recording's samples, among others)."""
        return self._robot.angle_reads

    @qi_method("lastThrowLanding", qi.Double, (qi.String,))
    def last_throw_landing(self, task: str) -> float:
        """Where the ball of the last played interpolation lands, thrown as ``task``'s."""
        if self._robot.played is None:
            raise ValueError("no throw has been played")
        return played_landing(self._robot.played, task)
