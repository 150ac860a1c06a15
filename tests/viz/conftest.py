"""Viz fixtures: a study service on a fresh SQLite file and the 3D page on a free port."""

from __future__ import annotations

import time
from collections.abc import Callable, Iterator
from pathlib import Path

import pytest

from demoshape.sim.teacher import SimulatedTeacher
from demoshape.store.database import Database
from demoshape.store.migrate import upgrade
from demoshape.study.protocol import paper_ballthrow
from demoshape.study.records import Throw
from demoshape.study.service import OrderOverride, Recorded, StudyService
from demoshape.viz import VizHandle, start_viz


@pytest.fixture
def service(tmp_path: Path) -> Iterator[StudyService]:
    """A study service over a freshly migrated database."""
    url = f"sqlite:///{tmp_path / 'demoshape.db'}"
    upgrade(url)
    database = Database(url)
    yield StudyService(database, tmp_path / "data")
    database.dispose()


@pytest.fixture
def viz(service: StudyService) -> Iterator[VizHandle]:
    """The 3D page on a free port, stopped after the test."""
    handle = start_viz(service, 0)
    yield handle
    handle.stop()


def enrol_active_first(
    service: StudyService, task_order: tuple[str, str] = ("forward", "backward")
) -> int:
    """A participant of a new paper study who meets the active condition first."""
    study = service.create_study(paper_ballthrow())
    override = OrderOverride(("active", "natural"), task_order, "test of the 3D page")
    return service.enrol(study.study.id, override).id


def simulated(teacher: SimulatedTeacher, target_m: float | None) -> Throw:
    """A simulated throw with its trajectories, as the study service stores it."""
    throw = teacher.demonstrate(target_m)
    return Throw(
        landing_distance_m=max(throw.landing_distance_m, 0.0),
        joints=tuple(tuple(row) for row in throw.joint_trajectory.tolist()),
        hand_poses=tuple(tuple(row) for row in throw.hand_trajectory.tolist()),
    )


def practise(service: StudyService, participant_id: int) -> None:
    """End familiarisation with three valid practice throws (no trajectories)."""
    for _ in range(3):
        service.record(participant_id, Throw(landing_distance_m=1.0))


def wait_for(condition: Callable[[], bool], timeout_s: float) -> float:
    """Seconds until ``condition()`` holds; fails the test after ``timeout_s``."""
    started = time.monotonic()
    while not condition():
        if time.monotonic() - started > timeout_s:
            pytest.fail(f"not within {timeout_s} s")
        time.sleep(0.01)
    return time.monotonic() - started


def record_aimed(service: StudyService, participant_id: int, teacher: SimulatedTeacher) -> Recorded:
    """One block throw aimed at the target area when the instruction asks for an interval."""
    instruction = service.session(participant_id).instruction
    target = instruction.robot_to_target_m if instruction.target_interval is not None else None
    return service.record(participant_id, simulated(teacher, target))
