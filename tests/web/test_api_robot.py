"""The study drives the robot: a session's instruction moves the simulated Pepper (a separate
``demoshape robot simulate`` process, over qi), the session shows the robot's state apart
from its version, and each throw stores how the robot got to its position."""

from __future__ import annotations

import csv
import io
import math

from demoshape.client import ApiClient
from support.api import START_POSE
from support.robot_station import (
    Body,
    arrived_at_instruction,
    at_instruction,
    enrol_active_first,
    session_when,
    submit_throw,
)
from support.simulated_robot import SimulatedRobot


def test_without_a_robot_the_session_shows_none_and_throws_are_unconfirmed(
    api: ApiClient, study_id: int
) -> None:
    pid = enrol_active_first(api, study_id)
    assert api.session(pid)["robot"] is None
    plain = submit_throw(api, pid, "a")
    assert plain["robot"] is None
    assert plain["demonstration"]["robot_moved_by"] == "unconfirmed"
    by_hand = submit_throw(api, pid, "b", robot_moved_by="manual")
    assert by_hand["demonstration"]["robot_moved_by"] == "manual"
    refused = api.raw.submit_demonstration(
        pid, {"landing_distance_m": 1.0, "robot_moved_by": "robot"}, idempotency_key="c"
    )
    assert refused.status_code == 422  # only the experimenter's "by hand" can be claimed
    listed = [d["robot_moved_by"] for d in api.demonstrations(pid)]
    assert listed == ["unconfirmed", "manual"]
    export = api.raw.export(study_id, "csv")
    rows = list(csv.DictReader(io.StringIO(export.text)))
    assert [row["robot_moved_by"] for row in rows] == ["unconfirmed", "manual"]
    stored = api.export(study_id)["participants"][0]["demonstrations"]
    assert [d["robot_moved_by"] for d in stored] == ["unconfirmed", "manual"]


def _moved_by(answer: Body) -> str:
    return str(answer["demonstration"]["robot_moved_by"])


def _near(a: float, b: float) -> bool:
    return abs(a - b) <= 0.01


def test_each_instruction_moves_the_robot_and_the_throw_says_how_it_got_there(
    station: ApiClient, simulated: SimulatedRobot
) -> None:
    api = station
    pid, shown = at_instruction(api, simulated)
    answer = submit_throw(api, pid, "t0")
    assert _moved_by(answer) == "robot"
    throws = 1
    while _near(answer["next"]["base_position_m"], shown["next"]["base_position_m"]):
        assert answer["robot"]["state"] == "arrived"  # the same position: nothing to do
        shown, answer = answer, submit_throw(api, pid, f"t{throws}")
        throws += 1
    assert answer["robot"]["state"] == "moving"  # from the answer that gives a new position
    # The stepped clock has not moved: the robot cannot have arrived, and the throw is
    # stored at once all the same.
    hurried = submit_throw(api, pid, "hurried")
    assert _moved_by(hurried) == "unconfirmed"
    by_hand = submit_throw(api, pid, "by-hand", robot_moved_by="manual")
    assert _moved_by(by_hand) == "manual"
    moving = api.raw.session(pid)
    assert moving.json()["robot"]["state"] in ("moving", "arrived")
    arrived = session_when(lambda: api.session(pid), arrived_at_instruction, simulated)
    # The robot's state is read apart from the records: arriving changes no version.
    assert arrived["version"] == moving.json()["version"] == by_hand["version"]
    assert arrived["robot"]["base_position_y_m"] is None  # one feature: the x is all it shows
    assert api.raw.session(pid).headers["ETag"] == moving.headers["ETag"]
    x, y, _ = simulated.motion.getRobotPosition(True)
    start_x, start_y = START_POSE[:2]
    # The frame starts where the robot stood (the protocol's natural position, 0 m) and
    # faces its heading then (0.3 rad), so the odometry moved by the goal along it.
    goal = arrived["next"]["base_position_m"]
    assert _near(x, start_x + goal * math.cos(START_POSE[2]))
    assert _near(y, start_y + goal * math.sin(START_POSE[2]))
    assert _moved_by(submit_throw(api, pid, "after")) == "robot"


def test_the_robot_serves_the_session_that_last_received_an_instruction(
    station: ApiClient, simulated: SimulatedRobot
) -> None:
    api = station
    study = int(api.create_study("paper-ballthrow")["id"])
    first, second = enrol_active_first(api, study), enrol_active_first(api, study)
    session_when(lambda: api.session(first), arrived_at_instruction, simulated)
    taken = session_when(lambda: api.session(second), arrived_at_instruction, simulated)
    assert _near(taken["next"]["base_position_m"], api.session(second)["next"]["base_position_m"])
    assert api.raw.participant(first).status_code == 200  # no instruction: the robot stays
    assert _moved_by(submit_throw(api, second, "b0")) == "robot"
    # The robot served the second session when the first one's throw came: unconfirmed,
    # wherever it stood; the answer gives the first session the robot again.
    answer = submit_throw(api, first, "a0")
    assert _moved_by(answer) == "unconfirmed"
    assert answer["robot"]["state"] in ("moving", "arrived")
    session_when(lambda: api.session(first), arrived_at_instruction, simulated)
    withdrawn = api.raw.withdraw(first)
    assert withdrawn.status_code == 200, withdrawn.text
    assert withdrawn.json()["robot"]["state"] == "connected"  # nothing left to follow
