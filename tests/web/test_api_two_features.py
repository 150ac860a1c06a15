"""A study over two features through the API: both measurements in, the robot's x and y and the
cell asked for out, in the exports and in the analysis's e_dev over the cells."""

from __future__ import annotations

import csv
import io
import zipfile

import pytest
from fastapi.testclient import TestClient

from demoshape.client import ApiClient
from demoshape.services import planners
from demoshape.services.context import ServiceContext
from two_features import in_active_block, small_grid_body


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


def test_a_one_feature_study_answers_as_before(api: ApiClient, study_id: int) -> None:
    pid = int(api.enrol(study_id)["id"])
    answer = api.submit_demonstration(pid, {"landing_distance_m": 0.9})
    assert answer["demonstration"]["lateral_offset_m"] is None
    assert answer["next"]["target_cell"] is None and answer["next"]["base_position_y_m"] is None
    refused = api.raw.submit_demonstration(pid, {"landing_distance_m": 0.9, "lateral_offset_m": 0})
    assert refused.status_code == 422
    assert refused.json()["errors"][0]["field"] == "lateral_offset_m"


def test_a_grid_policy_too_large_for_a_request_answers_503_until_solved(
    client: TestClient, api: ApiClient, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setattr(planners, "MAX_EXACT_WORK", 10)
    first = api.raw.create_study(protocol=small_grid_body())
    assert first.status_code == 503, first.text
    assert first.headers["Retry-After"] == "5"
    assert first.headers["content-type"] == "application/problem+json"
    assert "off the request path" in first.json()["detail"]
    context: ServiceContext = client.app.state.context  # type: ignore[attr-defined]
    context.planners.background.wait()
    assert api.raw.create_study(protocol=small_grid_body()).status_code == 201
