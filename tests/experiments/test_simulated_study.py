"""simulate-study end to end against a real uvicorn server on a fresh SQLite file."""

from __future__ import annotations

import json

import numpy as np
import pytest
from typer.testing import CliRunner, Result

from demoshape.cli import app
from demoshape.client import connect
from demoshape.experiments import simulated_study
from demoshape.experiments.simulated_study import (
    aim_of,
    questionnaire_answers,
    run_simulated_study,
    teacher_seeds,
)
from demoshape.experiments.simulated_study_report import render_table
from support.api import TOKEN
from support.server import Server
from support.shared_servers import SharedServers

pytestmark = pytest.mark.slow

NO_SUCH_STUDY = 999_999_999
"""A study id the shared server, whatever other tests stored on it, does not hold."""


@pytest.fixture
def server(shared_servers: SharedServers) -> Server:
    """The test process's plain shared server (each run makes its own study)."""
    return shared_servers.plain()


def simulate_study(url: str, *arguments: str) -> Result:
    """``demoshape simulate-study`` of one participant against the server at ``url``, with the
    API token in its environment (``arguments`` may name another count)."""
    return CliRunner().invoke(
        app,
        ["simulate-study", "--server", url, "--participants", "1", *arguments],
        env={"DEMOSHAPE_API_TOKEN": TOKEN},
    )


def test_two_participants_end_to_end(server: Server) -> None:
    result = run_simulated_study(server.url, TOKEN, participants=2, seed=7)
    assert len(result["participants"]) == 2
    with connect(server.url, TOKEN) as api:
        export = api.export(result["study_id"])
    demos = [d for p in export["participants"] for d in p["demonstrations"]]
    # Every submitted throw is in the export, with its trajectory and the commanded position.
    assert len(demos) == result["demonstrations_submitted"] == result["demonstrations_in_export"]
    assert all(len(d["joints"]) == 30 and len(d["hand_poses"]) == 30 for d in demos)
    for participant in export["participants"]:
        assert participant["state"] == "done"
        assert participant["questionnaire"] is not None
        blocks = [d for d in participant["demonstrations"] if d["phase"] == "block" and d["valid"]]
        assert len(blocks) == 2 * 2 * 12
        active = [d for d in blocks if d["condition"] == "active"]
        assert {d["robot_base_position_m"] for d in active} != {0.0}
        assert set(participant["e_dev"]) == {"natural", "active"}
    tasks = result["analysis"]["tasks"]
    assert set(tasks) == {"forward", "backward"}
    for analysis in tasks.values():
        assert analysis["summaries"]["natural"]["n"] == 2
        assert analysis["comparison"]["df"] == 1.0
    assert "forward" in render_table(result)


def test_two_features_end_to_end(server: Server) -> None:
    """The 2-D preset: its 3 x 3 exact policy is solved in the background (an active block
    waiting for it asks again after each retry_after_s), then every block covers the cells."""
    result = simulate_study(server.url, "--seed", "4", "--protocol", "paper-ballthrow-2d", "--json")
    assert result.exit_code == 0, result.output
    run = json.loads(result.stdout)
    with connect(server.url, TOKEN) as api:
        export = api.export(run["study_id"])
    assert export["protocol"]["body"]["lateral"]["interval"] == 0.2
    (participant,) = export["participants"]
    assert participant["state"] == "done"
    blocks = [d for d in participant["demonstrations"] if d["phase"] == "block" and d["valid"]]
    assert len(blocks) == 2 * 2 * 18
    assert all(d["lateral_offset_m"] is not None for d in blocks)
    active = [d for d in blocks if d["condition"] == "active"]
    assert {tuple(d["decision"]["target_cell"]) for d in active} == {
        (i, j) for i in range(3) for j in range(3)
    }
    assert {d["robot_base_position_y_m"] for d in active} == {-0.2, 0.0, 0.2}
    assert {d["robot_base_position_y_m"] for d in blocks if d["condition"] == "natural"} == {0.0}
    for analysis in run["analysis"]["tasks"].values():
        assert analysis["lateral_binning"]["interval"] == 0.2
        natural, active_e = (analysis["deviations"][c]["1"] for c in ("natural", "active"))
        assert active_e < natural


def test_same_seed_same_throws(server: Server) -> None:
    first = run_simulated_study(server.url, TOKEN, participants=1, seed=11)
    second = run_simulated_study(server.url, TOKEN, participants=1, seed=11)
    assert first["analysis"]["tasks"] == second["analysis"]["tasks"]
    assert first["study_id"] != second["study_id"]


def test_long_practice_is_ended_by_the_experimenter(
    server: Server, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setattr(simulated_study, "PRACTICE_LIMIT", 1)
    result = run_simulated_study(server.url, TOKEN, participants=1, seed=5)
    with connect(server.url, TOKEN) as api:
        export = api.export(result["study_id"])
    (participant,) = export["participants"]
    ended = [e for e in participant["events"] if e["kind"] == "familiarisation_ended"]
    practice = [d for d in participant["demonstrations"] if d["phase"] == "familiarisation"]
    assert len(ended) == len(practice) == 2
    assert participant["state"] == "done"


@pytest.mark.parametrize("by", ["id", "name"])
def test_cli_json_into_an_existing_study(server: Server, by: str) -> None:
    with connect(server.url, TOKEN) as api:
        study = api.create_study("paper-ballthrow", name=f"Simulated by {by}")
    result = simulate_study(server.url, "--seed", "3", "--study", str(study[by]), "--json")
    assert result.exit_code == 0, result.output
    assert json.loads(result.stdout)["study_id"] == study["id"]


@pytest.mark.parametrize(
    ("arguments", "message"),
    [
        (["--participants", "0"], "--participants must be at least 1"),
        (["--token", "wrong"], "401"),
        (["--study", str(NO_SUCH_STUDY)], "404"),
        (["--study", "no such study"], "there is no study named 'no such study'"),
        (["--protocol", "paper-ballthrow-3d"], "--protocol must be one of"),
        (["--protocol", "paper-ballthrow-2d", "--study", "1"], "--study names an existing"),
    ],
)
def test_cli_errors_are_one_line(server: Server, arguments: list[str], message: str) -> None:
    result = simulate_study(server.url, *arguments)
    assert result.exit_code == 2
    assert message in result.stderr
    assert len(result.stderr.strip().splitlines()) == 1


def test_cli_unreachable_server() -> None:
    result = simulate_study("http://127.0.0.1:9")
    assert result.exit_code == 2
    assert result.stderr.startswith("error: cannot reach")


def test_teacher_seeds_are_distinct_and_reproducible() -> None:
    assert teacher_seeds(5, 4) == teacher_seeds(5, 4)
    assert len(set(teacher_seeds(5, 4))) == 4


def test_aim_follows_the_instruction() -> None:
    active = {"condition": "active", "target_interval": 2, "robot_to_target_m": 0.8}
    assert aim_of(active) == 0.8
    assert (
        aim_of({"condition": "natural", "target_interval": None, "robot_to_target_m": 0.9}) is None
    )
    assert aim_of({"condition": None, "robot_to_target_m": 0.9}) is None


def test_questionnaire_answers_on_the_scale() -> None:
    answers = questionnaire_answers(["a", "b"], 1, 5, np.random.default_rng(0))
    assert set(answers) == {"a", "b"}
    assert all(1 <= v <= 5 for v in answers.values())
