"""Kinesthetic recording through the server, and the safety of a paused or withdrawn session:
the simulated Pepper (a separate ``demoshape robot simulate`` process, over qi) records what
its test hook's teacher does with the compliant arm, the next throw stores it and the export
carries it; stiffness comes back on every way out (stop, throw, pause, the server stopping);
pausing stops a move under way."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pytest
from fastapi.testclient import TestClient

from demoshape.client import ApiClient
from demoshape.web.app import create_app
from support.api import AUTH, settings_for
from support.robot_station import (
    arrived_at_instruction,
    at_instruction,
    enrol_active_first,
    robot_state,
    session_when,
    submit_throw,
    teach,
    teacher,
)
from support.simulated_robot import SimulatedRobot, wait_for

SQLITE_ONLY = pytest.mark.parametrize("database_backend", ["sqlite"], indirect=True)
"""For tests of the robot alone: the database's part is the first test's, on both backends."""


def _stiffness(simulated: SimulatedRobot) -> list[float]:
    return list(simulated.motion.getStiffnesses("RArm"))


def _exported_joints(api: ApiClient, study_id: int) -> list[Any]:
    demos = api.export(study_id)["participants"][0]["demonstrations"]
    return [d["joints"] for d in demos]


def test_a_recorded_demonstration_is_stored_with_the_next_throw_and_exported(
    station: ApiClient, simulated: SimulatedRobot
) -> None:
    api = station
    pid, _ = at_instruction(api, simulated)
    assert api.session(pid)["robot"]["recording"] == "none"
    started = api.recording(pid, True)
    assert started["recording"] == "recording"
    assert _stiffness(simulated) == [0.0] * 6
    teach(simulated)
    stopped = api.recording(pid, False)
    assert stopped["recording"] == "recorded"
    assert _stiffness(simulated) == [1.0] * 6
    assert api.session(pid)["robot"]["recording"] == "recorded"
    version = api.session(pid)["version"]

    stored = submit_throw(api, pid, "recorded")

    assert stored["demonstration"]["has_trajectory"] is True
    assert stored["robot"]["recording"] == "none"  # used: the next throw has none
    assert stored["version"] == version + 1  # record and stop wrote nothing
    plain = submit_throw(api, pid, "plain")
    assert plain["demonstration"]["has_trajectory"] is False
    study_id = api.participant(pid)["study_id"]
    joints, nothing = _exported_joints(api, study_id)
    assert nothing is None
    assert np.shape(joints) == (30, 6)
    np.testing.assert_allclose(joints[-1], teacher()[-1], atol=1e-6)
    hands = api.export(study_id)["participants"][0]["demonstrations"][0]["hand_poses"]
    assert np.shape(hands) == (30, 6) and np.all(np.isfinite(hands))


@SQLITE_ONLY
def test_a_throw_ends_a_recording_under_way_and_a_retry_of_it_is_a_replay(
    station: ApiClient, simulated: SimulatedRobot
) -> None:
    api = station
    pid, _ = at_instruction(api, simulated)
    api.recording(pid, True)
    teach(simulated)

    stored = submit_throw(api, pid, "during")

    assert stored["demonstration"]["has_trajectory"] is True
    assert _stiffness(simulated) == [1.0] * 6
    retried = api.raw.submit_demonstration(
        pid, {"landing_distance_m": 1.0}, idempotency_key="during"
    )
    assert retried.status_code == 201, retried.text
    assert retried.headers["Idempotent-Replayed"] == "true"
    assert retried.json()["demonstration"]["id"] == stored["demonstration"]["id"]


@SQLITE_ONLY
def test_pausing_ends_a_recording_restoring_stiffness_and_refuses_a_new_one(
    station: ApiClient, simulated: SimulatedRobot
) -> None:
    api = station
    pid, _ = at_instruction(api, simulated)
    api.recording(pid, True)
    assert _stiffness(simulated) == [0.0] * 6
    assert api.raw.pause(pid).status_code == 200
    wait_for(lambda: _stiffness(simulated) == [1.0] * 6)
    assert api.session(pid)["robot"]["recording"] == "none"
    refused = api.raw.recording(pid, True)
    assert refused.status_code == 409
    assert refused.headers["content-type"] == "application/problem+json"
    assert "paused" in refused.json()["detail"]
    assert api.raw.resume(pid).status_code == 200
    assert api.raw.recording(pid, False).status_code == 409  # nothing under way
    submit_throw(api, pid, "after")
    assert api.demonstrations(pid)[-1]["has_trajectory"] is False


def _moving(api: ApiClient, simulated: SimulatedRobot) -> tuple[int, float]:
    """A participant whose throws moved the robot to a new position, the base under way
    there and far from it; the participant and the goal."""
    pid, shown = at_instruction(api, simulated)
    throws = 0
    answer = shown
    while abs(answer["next"]["base_position_m"] - shown["next"]["base_position_m"]) <= 0.01:
        answer = submit_throw(api, pid, f"t{throws}")
        throws += 1
    wait_for(lambda: simulated.motion.moveIsActive())
    simulated.test.advance(0.1)
    return pid, answer["next"]["base_position_m"]


@SQLITE_ONLY
def test_a_participant_withdrawn_while_the_base_moves_stops_it_for_good(
    station: ApiClient, simulated: SimulatedRobot
) -> None:
    api = station
    pid, goal = _moving(api, simulated)
    stops = simulated.test.stops()

    withdrawn = api.raw.withdraw(pid, "the participant left")

    assert withdrawn.status_code == 200, withdrawn.text
    wait_for(lambda: simulated.test.stops() > stops)  # ALMotion.stopMove, over qi
    wait_for(lambda: not simulated.motion.moveIsActive())
    stopped = simulated.motion.getRobotPosition(True)
    simulated.test.advance(5.0)  # the whole move's time: a move left running would arrive
    assert simulated.motion.getRobotPosition(True) == stopped
    still = session_when(lambda: api.session(pid), robot_state("connected"))
    assert abs(still["robot"]["base_position_m"] - goal) > 0.01
    assert still["state"] == "withdrawn"


@SQLITE_ONLY
def test_a_session_that_is_paused_stops_a_move_under_way_and_moves_on_when_resumed(
    station: ApiClient, simulated: SimulatedRobot
) -> None:
    api = station
    pid, goal = _moving(api, simulated)
    stops = simulated.test.stops()

    paused = api.raw.pause(pid)

    assert paused.status_code == 200
    wait_for(lambda: simulated.test.stops() > stops)
    wait_for(lambda: not simulated.motion.moveIsActive())
    simulated.test.advance(5.0)  # the whole move's time: a move left running would arrive
    still = session_when(lambda: api.session(pid), robot_state("connected"))
    assert abs(still["robot"]["base_position_m"] - goal) > 0.01
    assert api.raw.resume(pid).status_code == 200
    back = session_when(lambda: api.session(pid), arrived_at_instruction, simulated)
    assert abs(back["robot"]["base_position_m"] - goal) <= 0.01


@SQLITE_ONLY
def test_recording_without_a_robot_is_refused(api: ApiClient, study_id: int) -> None:
    pid = enrol_active_first(api, study_id)
    refused = api.raw.recording(pid, True)
    assert refused.status_code == 409
    assert "no robot" in refused.json()["detail"]


@SQLITE_ONLY
def test_stopping_the_server_during_a_recording_restores_stiffness(
    tmp_path: Path, empty_database_url: str, simulated: SimulatedRobot
) -> None:
    settings = settings_for(tmp_path, empty_database_url).model_copy(
        update={"robot_url": simulated.url}
    )
    with TestClient(create_app(settings), headers=AUTH) as client:
        api = ApiClient(client)
        pid, _ = at_instruction(api, simulated)
        api.recording(pid, True)
        assert _stiffness(simulated) == [0.0] * 6
    assert _stiffness(simulated) == [1.0] * 6
