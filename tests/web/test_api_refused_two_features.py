"""Refused entries over two features, on SQLite and PostgreSQL: the lateral offset typed and the
robot's y are kept with the distance, listed, exported and re-entered; over one feature a
refusal is kept and exported exactly as before."""

from __future__ import annotations

from typing import Any

from demoshape.client import ApiClient
from support.two_features import in_active_block
from web.test_api_refused_entries import open_entries, record, refusal, submit


def _typed_under(step: dict[str, Any]) -> dict[str, Any]:
    """What the station showed: the instruction with its cell and the robot's y."""
    keys = ("step_index", "task", "condition", "demonstration_number", "demonstrations_needed")
    return {
        "state": "block",
        **{key: step[key] for key in keys},
        "target_interval": step["target_interval"],
        "base_position_m": step["base_position_m"],
        "target_cell": step["target_cell"],
        "base_position_y_m": step["base_position_y_m"],
    }


def test_a_refusal_keeps_the_lateral_offset_and_the_robots_y(api: ApiClient) -> None:
    study_id, pid = in_active_block(api)
    step = api.session(pid)["next"]
    body = refusal(
        landing_distance_m=0.5,
        lateral_offset_m=-0.13,
        robot_base_position_m=step["base_position_m"],
        robot_base_position_y_m=step["base_position_y_m"],
        instruction=_typed_under(step),
    )
    answer = record(api, pid, body)
    assert answer.status_code == 201, answer.text
    (listed,) = open_entries(api, pid)
    assert listed["id"] == answer.json()["id"]
    assert (listed["lateral_offset_m"], listed["robot_base_position_y_m"]) == (
        -0.13,
        step["base_position_y_m"],
    )
    assert listed["instruction"]["target_cell"] == step["target_cell"]
    assert listed["instruction"]["base_position_y_m"] == step["base_position_y_m"]
    (exported,) = api.export(study_id)["participants"][0]["refused_entries"]
    assert (exported["lateral_offset_m"], exported["robot_base_position_y_m"]) == (
        -0.13,
        step["base_position_y_m"],
    )
    assert exported["instruction"]["target_cell"] == step["target_cell"]


def test_a_re_entry_over_two_features_stores_both_measurements(api: ApiClient) -> None:
    _, pid = in_active_block(api)
    step = api.session(pid)["next"]
    entry = record(api, pid, refusal(lateral_offset_m=0.05, instruction=_typed_under(step))).json()
    session = api.session(pid)
    body = {
        "landing_distance_m": 0.5,
        "lateral_offset_m": entry["lateral_offset_m"],
        "resolves_refused_entry_id": entry["id"],
    }
    stored = submit(api, pid, body, f'"{session["version"]}"')
    assert stored.status_code == 201, stored.text
    assert stored.json()["demonstration"]["lateral_offset_m"] == 0.05
    assert open_entries(api, pid) == []


def test_a_two_feature_field_out_of_bounds_is_named(api: ApiClient) -> None:
    _, pid = in_active_block(api)
    for field in ("lateral_offset_m", "robot_base_position_y_m"):
        answer = record(api, pid, refusal(**{field: 5000.0}))
        assert answer.status_code == 422, answer.text
        assert [e["field"] for e in answer.json()["errors"]] == [field]
    bad_cell = refusal(instruction={"state": "block", "target_cell": [0, -1]})
    assert record(api, pid, bad_cell).status_code == 422
    assert open_entries(api, pid) == []


def test_a_one_feature_refusal_is_kept_as_before(api: ApiClient, study_id: int) -> None:
    pid = int(api.enrol(study_id)["id"])
    entry = record(api, pid, refusal()).json()
    assert (entry["lateral_offset_m"], entry["robot_base_position_y_m"]) == (None, None)
    (exported,) = api.export(study_id)["participants"][0]["refused_entries"]
    assert exported["instruction"] == refusal()["instruction"]
