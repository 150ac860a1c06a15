"""Simulated Pepper, ball flight and simulated teachers for the ball-throwing task (§IV-B).

Pure numpy kinematics (:mod:`.kinematics`) from the packaged primitive URDF, pybullet ball
flight in DIRECT mode (:mod:`.ballistics`, :mod:`.rollout`), a parametric throw
(:mod:`.parametric`) and seeded teachers (:mod:`.teacher`).
"""

from demoshape.sim.ballistics import BALL_MASS_KG, BALL_RADIUS_M, Flight, projectile_landing
from demoshape.sim.kinematics import (
    ARM_JOINTS,
    RECORDED_POSTURE,
    TRAJECTORY_JOINTS,
    LegPosture,
    hand_positions,
    hand_trajectory,
)
from demoshape.sim.model import PepperModel, load_pepper
from demoshape.sim.release import Release, ReleaseModel, ReleaseRule
from demoshape.sim.rollout import BallisticSimulator, ThrowOutcome, closed_form_landing_distance
from demoshape.sim.tasks import ThrowConfig, UncalibratedTaskError, task_config
from demoshape.sim.teacher import SimulatedTeacher, TeacherProfile, Throw, draw_profile
from demoshape.sim.urdf import urdf_path

__all__ = [
    "ARM_JOINTS",
    "BALL_MASS_KG",
    "BALL_RADIUS_M",
    "RECORDED_POSTURE",
    "TRAJECTORY_JOINTS",
    "BallisticSimulator",
    "Flight",
    "LegPosture",
    "PepperModel",
    "Release",
    "ReleaseModel",
    "ReleaseRule",
    "SimulatedTeacher",
    "TeacherProfile",
    "Throw",
    "ThrowConfig",
    "ThrowOutcome",
    "UncalibratedTaskError",
    "closed_form_landing_distance",
    "draw_profile",
    "hand_positions",
    "hand_trajectory",
    "load_pepper",
    "projectile_landing",
    "task_config",
    "urdf_path",
]
