"""The evaluation procedure on the robot: each pending trial thrown, its landing typed.

For each trial in the stored order the robot stands at its base position (where it stood
when the adapter connected; a robot pushed off it is driven back first), the experimenter
loads the ball and confirms, the robot plays the trial's trajectory at the task's time base,
the experimenter types where the ball landed, and the landing is committed before the next
throw. The prompts name the trial and the task, never the condition or the target, so the
experimenter measuring the landing does not know which policy threw it.

Whatever ends the procedure (the last trial, Ctrl-C, a lost robot, an error), the arm goes
back to ``StandInit`` and gets the stiffness it had before, as far as the robot can still be
reached: the price is a posture move on every exit, also after the last throw.
"""

from __future__ import annotations

from contextlib import suppress
from typing import Protocol

from demoshape.experiments.robot_evaluation_runs import (
    EvaluationRun,
    Trial,
    play_duration_s,
    record_outcome,
    record_played,
)
from demoshape.robot.adapter import ARRIVAL_TOLERANCE_M, Robot, RobotError
from demoshape.services.context import ServiceContext

REST_POSTURE = "StandInit"


class EvaluationRobot(Robot, Protocol):
    """A robot the evaluation can play on, whose arm it reads and restores."""

    def arm_angles(self) -> list[float]:
        """The right arm's six values (RShoulderPitch ... RHand)."""
        ...

    def arm_stiffness(self) -> list[float]:
        """The right arm's six stiffnesses."""
        ...

    def set_arm_stiffness(self, stiffness: float | list[float]) -> None:
        """Set the right arm's stiffness."""
        ...


class Experimenter(Protocol):
    """The person at the terminal: asked before each throw and for its landing."""

    def ready(self, number: int, total: int, task: str) -> bool:
        """Whether to throw trial ``number`` of ``total`` (False: skip it)."""
        ...

    def landing(self, number: int, total: int, task: str) -> float | None:
        """The measured landing (m along the task's direction), None if there is none."""
        ...


class ArmGuard:
    """Remembers the arm's stiffness on entry; on every exit the rest posture and that
    stiffness, as far as the robot can be reached."""

    def __init__(self, robot: EvaluationRobot) -> None:
        self._robot = robot
        self._stiffness: list[float] = []

    def __enter__(self) -> ArmGuard:
        self._stiffness = self._robot.arm_stiffness()
        return self

    def __exit__(self, *_: object) -> None:
        restore_arm(self._robot, self._stiffness)


def restore_arm(robot: EvaluationRobot, stiffness: list[float]) -> None:
    """The rest posture, then ``stiffness``; a robot that cannot be reached keeps what it has."""
    with suppress(RobotError):
        robot.go_to_posture(REST_POSTURE)
    with suppress(RobotError):
        robot.set_arm_stiffness(stiffness)


def to_base(robot: Robot) -> None:
    """Drive the robot back to its base position if it is more than 1 cm away."""
    if robot.base_position().distance_to(0.0, 0.0) > ARRIVAL_TOLERANCE_M:
        robot.move_base(0.0, 0.0)


def throw(context: ServiceContext, robot: Robot, trial: Trial) -> None:
    """Play the trial's trajectory at the task's time base from the base position."""
    to_base(robot)
    robot.play(trial.joints, duration_s=play_duration_s(trial.planned.task, len(trial.joints)))
    record_played(context, trial.id)


def run_trials(
    context: ServiceContext,
    run: EvaluationRun,
    robot: EvaluationRobot,
    experimenter: Experimenter,
) -> int:
    """Throw every pending trial of ``run`` and store its typed outcome; the count stored.

    The arm is restored on every way out (:class:`ArmGuard`); what was typed before an
    interruption is stored, the trial under way is not.
    """
    total = len(run.trials)
    stored = 0
    with ArmGuard(robot):
        robot.go_to_posture(REST_POSTURE)
        numbers = {t.id: k + 1 for k, t in enumerate(run.trials)}
        for trial in run.pending:
            number, task = numbers[trial.id], trial.planned.task
            landing: float | None = None
            if experimenter.ready(number, total, task):
                throw(context, robot, trial)
                landing = experimenter.landing(number, total, task)
                robot.go_to_posture(REST_POSTURE)
            record_outcome(context, run.id, trial.id, landing)
            stored += 1
    return stored
