"""The viz tests' steps and the secret the page under test admits.

A participant of a new paper study, practice and aimed throws, and a wait on a condition.
"""

from __future__ import annotations

import time
from collections.abc import Callable

import pytest

from demoshape.services import demonstrations, enrolment, sessions, studies
from demoshape.services.context import ServiceContext
from demoshape.services.demonstrations import Recorded
from demoshape.services.enrolment import OrderOverride
from demoshape.sim.teacher import SimulatedTeacher
from demoshape.study.protocol import paper_ballthrow
from demoshape.study.records import Throw

SECRET = "the-viz-secret-of-the-tests"
"""What the page of the ``viz`` fixture admits (in the ``X-Demoshape-Viz-Secret`` header)."""


def enrol_active_first(
    context: ServiceContext, task_order: tuple[str, str] = ("forward", "backward")
) -> int:
    """A participant of a new paper study who meets the active condition first."""
    study = studies.create_study(context, paper_ballthrow())
    override = OrderOverride(("active", "natural"), task_order, "test of the 3D page")
    return enrolment.enrol(context, study.id, override).id


def simulated(teacher: SimulatedTeacher, target_m: float | None) -> Throw:
    """A simulated throw with its trajectories, as the study context stores it."""
    throw = teacher.demonstrate(target_m)
    return Throw(
        landing_distance_m=max(throw.landing_distance_m, 0.0),
        joints=tuple(tuple(row) for row in throw.joint_trajectory.tolist()),
        hand_poses=tuple(tuple(row) for row in throw.hand_trajectory.tolist()),
    )


def practise(context: ServiceContext, participant_id: int) -> None:
    """End familiarisation with three valid practice throws (no trajectories)."""
    for _ in range(3):
        demonstrations.record(context, participant_id, Throw(landing_distance_m=1.0))


def wait_for(condition: Callable[[], bool], timeout_s: float) -> float:
    """Seconds until ``condition()`` holds; fails the test after ``timeout_s``."""
    started = time.monotonic()
    while not condition():
        if time.monotonic() - started > timeout_s:
            pytest.fail(f"not within {timeout_s} s")
        time.sleep(0.01)
    return time.monotonic() - started


def record_aimed(
    context: ServiceContext, participant_id: int, teacher: SimulatedTeacher
) -> Recorded:
    """One block throw aimed at the target area when the instruction asks for an interval."""
    instruction = sessions.session(context, participant_id).instruction
    target = instruction.robot_to_target_m if instruction.target_interval is not None else None
    return demonstrations.record(context, participant_id, simulated(teacher, target))
