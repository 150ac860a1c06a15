"""``simulate-study --robot``: simulated participants at a station whose real server drives the
simulated Pepper (a separate ``demoshape robot simulate --stepped-clock`` process). The whole
loop runs over HTTP and qi: instruction, base move, a kinesthetic demonstration recorded
through the server while the simulator's teach hook moves the arm, the typed landing. A
reduced protocol (one task, four throws a block) keeps it to one participant's few throws."""

from __future__ import annotations

import json
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from typer.testing import CliRunner

from demoshape.cli import app
from demoshape.client import connect
from support.api import TOKEN
from support.robot_station import robot_server
from support.server import Server
from support.simulated_robot import SimulatedRobot

pytestmark = pytest.mark.slow


@pytest.fixture
def lab(tmp_path: Path) -> Iterator[tuple[Server, SimulatedRobot]]:
    """A server with the simulated robot attached."""
    with robot_server(tmp_path) as running:
        yield running


def _reduced_study(server: Server) -> int:
    """The paper's protocol cut down: the forward task, four throws a block, one practice."""
    with connect(server.url, TOKEN) as api:
        paper = api.create_study("paper-ballthrow", name="paper")["protocol"]
        protocol: dict[str, Any] = {
            **paper,
            "tasks": paper["tasks"][:1],
            "demonstrations_per_block": 4,
            "familiarisation": {**paper["familiarisation"], "consecutive_valid": 1},
            "planner": {"kind": "exact", "objective": "deviation"},
        }
        return int(api.create_study(protocol=protocol, name="reduced")["id"])


# The server samples the arm as the simulator moves it, in real time: beside another test
# worker's load a sample period can stretch past the swing.
@pytest.mark.solo
def test_simulated_participants_throw_at_a_station_that_drives_the_robot(
    lab: tuple[Server, SimulatedRobot],
) -> None:
    server, simulated = lab
    study = _reduced_study(server)
    arguments = ["--server", server.url, "--participants", "1", "--seed", "4"]
    result = CliRunner().invoke(
        app,
        ["simulate-study", *arguments, "--study", str(study), "--robot", simulated.url, "--json"],
        env={"DEMOSHAPE_API_TOKEN": TOKEN},
    )
    assert result.exit_code == 0, result.output
    ran = json.loads(result.stdout)
    submitted = ran["demonstrations_submitted"]
    assert ran["robot"] == simulated.url
    assert ran["robot_moved_by"] == {"robot": submitted, "manual": 0, "unconfirmed": 0}
    with connect(server.url, TOKEN) as api:
        (participant,) = api.export(study)["participants"]
    assert participant["state"] == "done"
    demos = participant["demonstrations"]
    assert len(demos) == submitted
    # Each throw carries the server's recording: 30 samples of the arm the teacher moved.
    joints = np.array([d["joints"] for d in demos])
    hands = np.array([d["hand_poses"] for d in demos])
    assert joints.shape == hands.shape == (submitted, 30, 6)
    assert np.all(np.isfinite(hands))
    assert np.ptp(joints[:, :, 0], axis=1).min() > 0.1  # the shoulder swung in every throw
    active = [d for d in demos if d["condition"] == "active" and d["phase"] == "block"]
    assert len({d["robot_base_position_m"] for d in active}) > 1  # the robot moved


def test_a_robot_that_cannot_be_reached_is_one_line_and_exit_code_2() -> None:
    # The robot is reached first: no server is needed to be refused.
    arguments = ["--server", "http://127.0.0.1:9", "--robot", "tcp://127.0.0.1:9"]
    result = CliRunner().invoke(
        app,
        ["simulate-study", *arguments],
        env={"DEMOSHAPE_API_TOKEN": TOKEN},
    )
    assert result.exit_code == 2
    assert "cannot reach the simulated robot" in result.stderr
    assert len(result.stderr.strip().splitlines()) == 1
