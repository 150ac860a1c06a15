"""A study over two features through the API: both measurements in, the robot's x and y and the
cell asked for out, in the exports and in the analysis's e_dev over the cells."""

from __future__ import annotations

import csv
import io
import zipfile
from unittest.mock import ANY

import pytest
from fastapi.testclient import TestClient

from demoshape.client import ApiClient
from demoshape.planning.files import file_lock
from demoshape.services import planners
from demoshape.services.context import ServiceContext
from support.two_features import in_active_block, small_grid_body, small_grid_protocol


def test_a_block_over_the_cells_end_to_end(api: ApiClient) -> None:
    _, pid = in_active_block(api)
    session = api.session(pid)
    assert session["robot_base_position_y_m"] == 0.0
    for _ in range(4):
        step = session["next"]
        i1, i2 = step["target_cell"]
        assert step["target_interval"] == i1 * 2 + i2
        body = {
            "landing_distance_m": step["robot_to_target_m"],
            "lateral_offset_m": step["robot_to_target_y_m"],
        }
        session = api.submit_demonstration(pid, body)
        demo = session["demonstration"]
        assert demo["interval"] == step["target_interval"] and demo["valid"]
        assert demo["decision"]["target_cell"] == [i1, i2]
        assert demo["robot_base_position_y_m"] == step["base_position_y_m"]
        assert demo["lateral_offset_m"] == step["robot_to_target_y_m"]
    after = api.session(pid)
    block = next(s for s in after["steps"] if s["kind"] == "block" and s["complete"])
    assert block["counts"] == [1, 1, 1, 1] and block["deviation"] == 0.0
    study_id = int(api.participant(pid)["study_id"])
    export = api.export(study_id)
    (exported,) = export["participants"]
    assert exported["e_dev"]["active"]["forward"] == 0.0
    ys = {d["robot_base_position_y_m"] for d in exported["demonstrations"] if d["valid"]}
    assert ys == {-0.1, 0.1}
    rows = list(csv.DictReader(io.StringIO(api.raw.export(study_id, "csv").text)))
    assert {r["target_cell"] for r in rows} == {"0 0", "0 1", "1 0", "1 1"}
    assert {r["lateral_offset_m"] for r in rows} == {"-0.1", "0.1"}
    analysis = api.analysis(study_id)["tasks"]["forward"]["deviation"]
    assert analysis["deviations"]["active"] == {"1": 0.0}
    assert analysis["lateral_binning"]["low"] == -0.2


def test_the_paper_zip_carries_the_second_feature(api: ApiClient) -> None:
    _, pid = in_active_block(api)
    thrown = []
    for _ in range(4):
        step = api.session(pid)["next"]
        body = {
            "landing_distance_m": step["robot_to_target_m"],
            "lateral_offset_m": step["robot_to_target_y_m"],
        }
        thrown.append((body, step["base_position_y_m"], step["target_cell"]))
        api.submit_demonstration(pid, body)
    participant = api.participant(pid)
    ordinal = participant["ordinal"]
    archive = zipfile.ZipFile(io.BytesIO(api.export(int(participant["study_id"]), "paper")))
    folder = "forward/active/"
    lateral = archive.read(f"{folder}lateral_offsets_sub_{ordinal}.csv").decode().split()
    assert [float(v) for v in lateral] == [body["lateral_offset_m"] for body, _, _ in thrown]
    robot_y = archive.read(f"{folder}robot_base_y_sub_{ordinal}.csv").decode().split()
    assert [float(v) for v in robot_y] == [y for _, y, _ in thrown]
    cells = archive.read(f"{folder}target_cells_sub_{ordinal}.csv").decode().splitlines()
    assert cells == [f"{i} {j}" for _, _, (i, j) in thrown]


@pytest.mark.parametrize(
    ("body", "field"),
    [
        ({"landing_distance_m": 0.9}, "lateral_offset_m"),
        ({"landing_distance_m": 0.9, "lateral_offset_m": 20.0}, "lateral_offset_m"),
        (
            {"landing_distance_m": 0.9, "lateral_offset_m": 0.0, "robot_base_position_y_m": 2.0},
            "robot_base_position_y_m",
        ),
    ],
)
def test_a_missing_or_implausible_second_measurement_is_named(
    api: ApiClient, body: dict[str, float], field: str
) -> None:
    _, pid = in_active_block(api)
    response = api.raw.submit_demonstration(pid, body)
    assert response.status_code == 422, response.text
    assert response.headers["content-type"] == "application/problem+json"
    assert [e["field"] for e in response.json()["errors"]] == [field]


def test_a_y_travel_limit_of_zero_is_stored_and_read_back(api: ApiClient) -> None:
    body = small_grid_body()
    body["geometry"] |= {"travel_min_y": 0.0, "travel_max_y": 0.5, "natural_base_y": 0.0}
    created = api.raw.create_study(protocol=body)
    assert created.status_code == 201, created.text
    geometry = api.study(int(created.json()["id"]))["protocol"]["geometry"]
    assert (geometry["travel_min_y"], geometry["travel_max_y"]) == (0.0, 0.5)
    assert created.json()["protocol_checksum"] == api.studies()[0]["protocol_checksum"]


def test_a_one_feature_study_answers_as_before(api: ApiClient, study_id: int) -> None:
    pid = int(api.enrol(study_id)["id"])
    answer = api.submit_demonstration(pid, {"landing_distance_m": 0.9})
    assert answer["demonstration"]["lateral_offset_m"] is None
    assert answer["next"]["target_cell"] is None and answer["next"]["base_position_y_m"] is None
    refused = api.raw.submit_demonstration(pid, {"landing_distance_m": 0.9, "lateral_offset_m": 0})
    assert refused.status_code == 422
    assert refused.json()["errors"][0]["field"] == "lateral_offset_m"


def test_a_grid_policy_too_large_for_a_request_is_solved_after_the_study_is_created(
    client: TestClient, api: ApiClient, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setattr(planners, "MAX_EXACT_WORK", 10)
    context: ServiceContext = client.app.state.context  # type: ignore[attr-defined]
    path = planners.policy_path(context.data_dir, small_grid_protocol())
    with file_lock(path):  # as a command solving the same policy holds it
        created = api.raw.create_study(protocol=small_grid_body())
        assert created.status_code == 201, created.text
        solving = {"state": "solving", "detail": ANY, "retry_after_s": 5}
        assert created.json()["planner"] == solving
        study_id = int(created.json()["id"])
        assert api.study(study_id)["planner"] == solving
        assert [s["planner"] for s in api.studies()] == [solving]
        pid = _past_familiarisation(api, study_id)
        waiting = api.session(pid)["next"]
        assert waiting["planner"] == solving and waiting["condition"] == "active"
        assert waiting["base_position_m"] is None and waiting["target_cell"] is None
        refused = api.raw.submit_demonstration(pid, _throw(0.9, 0.0))
        assert refused.status_code == 409, refused.text
        assert refused.headers["content-type"] == "application/problem+json"
        assert refused.headers["Retry-After"] == "5"
        assert refused.json()["type"] == "tag:demoshape,2026:problem/planner-solving"
        details = api.raw.health_details()
        assert details.status_code == 200 and details.json()["status"] == "ok"
        planner_check = details.json()["checks"]["planners"]
        assert planner_check["detail"] == f"exact policy being solved for studies {study_id}"
    assert context.solver.wait(60)
    assert api.study(study_id)["planner"] == {
        "state": "ready",
        "detail": None,
        "retry_after_s": None,
    }
    instruction = api.session(pid)["next"]
    assert instruction["planner"] is None and instruction["target_cell"] is not None
    body = _throw(instruction["robot_to_target_m"], instruction["robot_to_target_y_m"])
    assert api.raw.submit_demonstration(pid, body).status_code == 201


def test_a_failed_solve_is_named_in_the_study_the_block_and_health(
    client: TestClient, api: ApiClient, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setattr(planners, "MAX_EXACT_WORK", 10)
    context: ServiceContext = client.app.state.context  # type: ignore[attr-defined]
    planners.policy_path(context.data_dir, small_grid_protocol()).mkdir(parents=True)
    study_id = int(api.create_study(protocol=small_grid_body())["id"])
    assert context.solver.wait(60)
    planner = api.study(study_id)["planner"]
    assert planner["state"] == "failed" and planner["retry_after_s"] is None
    assert "IsADirectoryError" in planner["detail"]
    pid = _past_familiarisation(api, study_id)
    assert api.session(pid)["next"]["planner"] == planner
    refused = api.raw.submit_demonstration(pid, _throw(0.9, 0.0))
    assert refused.status_code == 409, refused.text
    assert refused.json()["type"] == "tag:demoshape,2026:problem/planner-failed"
    assert "IsADirectoryError" in refused.json()["detail"]
    assert "Retry-After" not in refused.headers
    details = api.raw.health_details().json()
    assert details["failed"] == ["planners"]
    assert planner["detail"] in details["checks"]["planners"]["detail"]


def _throw(distance: float, lateral: float | None) -> dict[str, float | None]:
    return {"landing_distance_m": distance, "lateral_offset_m": lateral}


def _past_familiarisation(api: ApiClient, study_id: int) -> int:
    """A participant starting with the active condition, past familiarisation."""
    enrolled = api.enrol(
        study_id,
        condition_order=["active", "natural"],
        task_order=["forward", "backward"],
        override_reason="test order",
    )
    pid = int(enrolled["id"])
    api.end_familiarisation(pid)
    return pid
