"""Choosing the station's robot through the API: ``PUT /api/station/robot`` attaches the
simulated Pepper (a separate ``demoshape robot simulate`` process, over qi) by its address,
replacing and releasing the robot attached before, and ``DELETE`` releases it (the arm's
stiffness restored); a bad address is a 422 naming ``url``, and never a credential echoed."""

from __future__ import annotations

import ctypes
import multiprocessing
import socket
from collections.abc import Iterator
from pathlib import Path

import pytest
from fastapi.testclient import TestClient

from demoshape.client import ApiClient
from demoshape.station.link import LinkAddress
from demoshape.web.app import WorkerOf, create_app
from support.api import AUTH, settings_for
from support.robot_station import arrived_at_instruction, enrol_active_first, session_when
from support.simulated_robot import SimulatedRobot

SQLITE_ONLY = pytest.mark.parametrize("database_backend", ["sqlite"], indirect=True)


def _stiffness(simulated: SimulatedRobot) -> list[float]:
    return list(simulated.motion.getStiffnesses("RArm"))


@pytest.fixture
def second() -> Iterator[SimulatedRobot]:
    """Another simulated Pepper, for a station that changes robot."""
    robot = SimulatedRobot()
    yield robot
    robot.close()


def test_a_robot_attached_by_address_is_driven_and_detaching_releases_it(
    api: ApiClient, study_id: int, simulated: SimulatedRobot
) -> None:
    assert api.station_robot() == {"url": None, "state": None}
    pid = enrol_active_first(api, study_id)
    assert api.session(pid)["robot"] is None

    attached = api.attach_robot(f"  {simulated.url}  ")

    assert attached["url"] == simulated.url
    assert attached["state"] in ("disconnected", "connecting", "connected", "moving")
    session_when(lambda: api.session(pid), arrived_at_instruction, simulated)
    assert api.recording(pid, True)["recording"] == "recording"
    assert _stiffness(simulated) == [0.0] * 6

    assert api.detach_robot() == {"url": None, "state": None}

    assert _stiffness(simulated) == [1.0] * 6  # released before the answer
    assert api.session(pid)["robot"] is None
    assert api.station_robot()["url"] is None
    assert api.detach_robot()["url"] is None  # nothing attached: nothing to do


@SQLITE_ONLY
def test_attaching_another_robot_releases_the_first_and_drives_the_second(
    api: ApiClient, study_id: int, simulated: SimulatedRobot, second: SimulatedRobot
) -> None:
    pid = enrol_active_first(api, study_id)
    api.attach_robot(simulated.url)
    shown = session_when(lambda: api.session(pid), arrived_at_instruction, simulated)
    api.recording(pid, True)
    assert _stiffness(simulated) == [0.0] * 6

    assert api.attach_robot(second.url)["url"] == second.url

    assert _stiffness(simulated) == [1.0] * 6
    first_pose = simulated.motion.getRobotPosition(True)
    back = session_when(lambda: api.session(pid), arrived_at_instruction, second)
    assert back["next"]["base_position_m"] == shown["next"]["base_position_m"]
    assert back["robot"]["recording"] == "none"  # the first robot's recording went with it
    simulated.test.advance(5.0)
    assert simulated.motion.getRobotPosition(True) == first_pose  # nobody drives it now
    assert _stiffness(second) == [1.0] * 6
    session_when(lambda: api.session(pid), arrived_at_instruction, second)
    assert api.station_robot() == {"url": second.url, "state": "connected"}


@SQLITE_ONLY
@pytest.mark.parametrize(
    "url",
    [
        "",
        "http://127.0.0.1:9559",
        "pepper:9559",
        "tcp://pepper",
        "tcp://pepper:0",
        "tcp://pepper:70000",
        "tcp://pepper:port",
        "tcp://:9559",
        "tcp://pep per:9559",
        "tcp://pepper:9559/ALMotion",
        "tcp://pepper:9559?user=nao",
        "tcps://nao:s3cret-pw@pepper:9503",
        "tcps://s3cret-pw@pepper:9503",
    ],
)
def test_a_bad_address_is_422_naming_the_field_and_attaches_nothing(
    api: ApiClient, url: str
) -> None:
    refused = api.raw.attach_robot(url)
    assert refused.status_code == 422, refused.text
    assert refused.headers["content-type"] == "application/problem+json"
    assert [e["field"] for e in refused.json()["errors"]] == ["url"]
    assert "s3cret" not in refused.text  # a credential is never repeated
    assert api.station_robot()["url"] is None


@SQLITE_ONLY
def test_choosing_the_robot_needs_a_token(client: TestClient) -> None:
    anonymous = ApiClient(TestClient(client.app))
    assert anonymous.raw.station_robot().status_code == 401
    assert anonymous.raw.attach_robot("tcp://127.0.0.1:9559").status_code == 401
    assert anonymous.raw.detach_robot().status_code == 401


@SQLITE_ONLY
def test_a_worker_whose_robot_process_never_completes_the_handshake_answers_503(
    client: TestClient, tmp_path: Path, empty_database_url: str
) -> None:
    """``client``'s app did the start-up on the database a worker of the server shares; the
    worker's parent accepts the link's connection and never speaks."""
    with socket.socket(socket.AF_UNIX, socket.SOCK_STREAM) as parent:
        parent.bind(str(tmp_path / "desk"))
        parent.listen()
        flag = multiprocessing.get_context("spawn").RawValue(ctypes.c_bool, False)
        address = LinkAddress(str(tmp_path / "desk"), b"k" * 32, flag, "0" * 32)
        worker = create_app(settings_for(tmp_path, empty_database_url), WorkerOf(None, address))
        with TestClient(worker, headers=AUTH) as worker_client:
            api = ApiClient(worker_client)
            assert api.station_robot() == {"url": None, "state": None}  # asks nothing
            answer = api.raw.attach_robot("tcp://127.0.0.1:1")
    assert answer.status_code == 503, answer.text
    assert answer.headers["content-type"] == "application/problem+json"
    assert "handshake" in answer.json()["detail"]
