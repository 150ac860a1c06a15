"""The adaptive planner in a study: it learns the teacher's bias and aims off the centres."""

from __future__ import annotations

from typing import Any

from demoshape.client import ApiClient


def _active_session(api: ApiClient) -> tuple[int, dict[str, Any]]:
    study = api.raw.create_study("paper-ballthrow-adaptive")
    assert study.status_code == 201, study.text
    assert study.json()["protocol"]["planner"]["kind"] == "adaptive"
    participant = api.raw.enrol(
        study.json()["id"],
        condition_order=["active", "natural"],
        task_order=["forward", "backward"],
        override_reason="adaptive test",
    )
    assert participant.status_code == 201, participant.text
    pid = int(participant.json()["id"])
    for key in range(3):
        api.raw.submit_demonstration(
            pid, {"landing_distance_m": 1.0}, idempotency_key=f"practice-{key}"
        )
    session = api.session(pid)
    assert session["next"]["condition"] == "active", session
    return pid, session["next"]


def test_a_teacher_who_throws_long_is_learnt_and_compensated(api: ApiClient) -> None:
    pid, instruction = _active_session(api)
    assert instruction["planner_name"] == "adaptive"
    assert instruction["planner_belief"]["observations"] == 0
    # The teacher lands 0.15 m beyond wherever the robot asks them to aim.
    for k in range(8):
        distance = round(instruction["robot_to_target_m"] + 0.15, 4)
        response = api.raw.submit_demonstration(
            pid, {"landing_distance_m": distance}, idempotency_key=f"active-{k}"
        )
        assert response.status_code == 201, response.text
        body = response.json()
        assert body["demonstration"]["decision"]["planner_belief"] == instruction["planner_belief"]
        instruction = body["next"]
    belief = instruction["planner_belief"]
    assert belief["observations"] == 8
    # 0.15 m is 0.75 intervals of 0.2 m.
    assert 0.5 < belief["bias_mean"] < 1.0
    assert belief["bias_sd"] < 0.3
    exported = api.export(_study_of(api, pid), "json")
    decisions = [
        d["decision"]["planner_belief"]
        for p in exported["participants"]
        for d in p["demonstrations"]
        if d["condition"] == "active"
    ]
    assert len(decisions) == 8 and all(d is not None for d in decisions)


def test_adaptive_aims_are_not_restricted_to_interval_centres(api: ApiClient) -> None:
    pid, instruction = _active_session(api)
    distances = set()
    for k in range(6):
        distances.add(instruction["robot_to_target_m"])
        landing = round(instruction["robot_to_target_m"] - 0.12, 4)
        body = api.submit_demonstration(
            pid, {"landing_distance_m": max(landing, 0.31)}, idempotency_key=f"aim-{k}"
        )
        instruction = body["next"]
        assert 0.4 - 1e-9 <= instruction["robot_to_target_m"] <= 1.4 + 1e-9
    centres = {0.4, 0.6, 0.8, 1.0, 1.2, 1.4}
    assert any(min(abs(d - c) for c in centres) > 0.01 for d in distances)


def _study_of(api: ApiClient, pid: int) -> int:
    return int(api.participant(pid)["study_id"])
