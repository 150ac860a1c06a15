"""The throwing tasks the simulator is calibrated for, and how faithfully it replays them.

Each task's release model (:mod:`.release`) was fitted to the paper's 408 recorded throws of
that task (17 main participants x 2 conditions x 12; pilots excluded) by
:func:`demoshape.sim.calibration.fit_release`; ``tests/sim/test_task_calibration.py`` refits
it from the recordings when they are present and checks these numbers. The fidelity is what
replaying every recorded throw in pybullet gives against the measured landings, in sample and
under participant-grouped cross-validation (fit on 16 participants, replay the 17th).

What the fidelity says: the simulated landings follow the measured ones only loosely
(Pearson r 0.47 forward, 0.37 backward; mean absolute error 0.21 m and 0.24 m, a fifth of the
landing distance): the 30 samples of a recording do not determine its landing. The fitted
numbers say why: the backward recordings barely move along the throw, so most of a backward
throw's speed is the fitted push (1.4 m/s) rather than the recorded hand, and its time base
(0.22 s a sample) is more than twice the forward one. A policy evaluated in this simulator is
judged by a model of the robot fitted to the recordings, not by the robot.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from demoshape.sim.kinematics import RECORDED_POSTURE, LegPosture
from demoshape.sim.release import ReleaseModel


@dataclass(frozen=True)
class ThrowConfig:
    """How a joint trajectory becomes a throw: the release model and the leg posture."""

    release: ReleaseModel
    posture: LegPosture = RECORDED_POSTURE

    @property
    def direction(self) -> int:
        """+1 when the task throws forward (the robot's +x), -1 behind the robot."""
        return self.release.direction


@dataclass(frozen=True)
class ReplayFidelity:
    """Replayed against measured landings: the figures ``replay-paper-data`` reports."""

    throws: int
    measured_mean_m: float
    simulated_mean_m: float
    mae_m: float
    correlation: float
    negative: int

    def as_dict(self) -> dict[str, Any]:
        """JSON-ready fields."""
        return {
            "throws": self.throws,
            "measured_mean_m": self.measured_mean_m,
            "simulated_mean_m": self.simulated_mean_m,
            "mae_m": self.mae_m,
            "correlation": self.correlation,
            "negative": self.negative,
        }


@dataclass(frozen=True)
class TaskCalibration:
    """A task's calibrated throw and its replay fidelity (in sample and cross-validated)."""

    task: str
    config: ThrowConfig
    in_sample: ReplayFidelity
    cross_validated: ReplayFidelity


class UncalibratedTaskError(ValueError):
    """The simulator has no calibrated throw for this task."""

    def __init__(self, task: str) -> None:
        known = ", ".join(CALIBRATIONS)
        super().__init__(f"the simulator is not calibrated for task {task!r} (only {known})")
        self.task = task


CALIBRATIONS: dict[str, TaskCalibration] = {
    "forward": TaskCalibration(
        "forward",
        ThrowConfig(ReleaseModel(period_s=0.0932, push_speed_m_s=0.450, direction=1)),
        in_sample=ReplayFidelity(408, 0.939, 0.950, 0.205, 0.471, 0),
        cross_validated=ReplayFidelity(408, 0.939, 0.950, 0.208, 0.463, 0),
    ),
    "backward": TaskCalibration(
        "backward",
        ThrowConfig(ReleaseModel(period_s=0.2157, push_speed_m_s=1.416, direction=-1)),
        in_sample=ReplayFidelity(408, 0.901, 0.908, 0.235, 0.374, 0),
        cross_validated=ReplayFidelity(408, 0.901, 0.907, 0.245, 0.348, 0),
    ),
}
"""Fitted launch elevations are 0 (level) for both tasks, the lower bound of the fit: a
level release replays the recordings best of the launches from level to 60 degrees up."""


def calibration(task: str) -> TaskCalibration:
    """The calibration of ``task`` (:class:`UncalibratedTaskError` when there is none)."""
    try:
        return CALIBRATIONS[task]
    except KeyError:
        raise UncalibratedTaskError(task) from None


def task_config(task: str) -> ThrowConfig:
    """The calibrated throw of ``task`` ("forward" or "backward")."""
    return calibration(task).config
