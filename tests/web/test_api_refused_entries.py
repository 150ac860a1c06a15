"""Refused entries over the API: recorded once, listed until dealt with, re-entered or dismissed
exactly once, never advancing the session's version, and in the JSON export."""

from __future__ import annotations

from typing import Any

import httpx

from demoshape.client import ApiClient, paths


def refusal(key: str = "queued-1", **changes: Any) -> dict[str, Any]:
    """A station's record of a queued entry the server answered with 412."""
    body: dict[str, Any] = {
        "key": key,
        "landing_distance_m": 0.7,
        "robot_base_position_m": 0.35,
        "instruction": {
            "state": "block",
            "step_index": 1,
            "task": "forward",
            "condition": "active",
            "demonstration_number": 3,
            "demonstrations_needed": 12,
            "target_interval": 2,
            "base_position_m": 0.35,
        },
        "station": "station A",
        "status": 412,
        "reason": "the session changed since version 4 (now 5)",
        "typed_at": "2026-12-16T10:00:00Z",
    }
    return body | changes


def record(api: ApiClient, pid: int, body: dict[str, Any]) -> httpx.Response:
    return api.raw.record_refused_entry(pid, body)


def open_entries(api: ApiClient, pid: int) -> list[dict[str, Any]]:
    return list(api.refused_entries(pid))


def dismiss(api: ApiClient, pid: int, refusal_id: int, reason: Any) -> httpx.Response:
    return api.raw.dismiss_refused_entry(pid, refusal_id, reason)


def submit(
    api: ApiClient, pid: int, body: dict[str, Any], if_match: str | None = None
) -> httpx.Response:
    headers = {} if if_match is None else {"If-Match": if_match}
    return api.raw.request("POST", paths.demonstrations(pid), json=body, headers=headers)


def _participant(api: ApiClient, study_id: int) -> int:
    return int(api.enrol(study_id)["id"])


def test_a_refusal_is_kept_once_and_leaves_the_version_alone(api: ApiClient, study_id: int) -> None:
    pid = _participant(api, study_id)
    version = api.session(pid)["version"]
    first = record(api, pid, refusal())
    assert first.status_code == 201, first.text
    entry = first.json()
    assert (entry["landing_distance_m"], entry["robot_base_position_m"]) == (0.7, 0.35)
    assert entry["instruction"]["condition"] == "active"
    assert (entry["station"], entry["status"], entry["closed_at"]) == ("station A", 412, None)
    again = record(api, pid, refusal(landing_distance_m=0.9))
    assert again.status_code == 201
    assert again.headers["Idempotent-Replayed"] == "true"
    assert again.json()["id"] == entry["id"]
    assert again.json()["landing_distance_m"] == 0.7
    assert [e["id"] for e in open_entries(api, pid)] == [entry["id"]]
    assert api.session(pid)["version"] == version
    assert api.raw.session(pid).headers["ETag"] == f'"{version}"'


def test_a_refusal_needs_a_participant_a_reason_and_a_refusing_status(
    api: ApiClient, study_id: int
) -> None:
    pid = _participant(api, study_id)
    assert record(api, 999, refusal()).status_code == 404
    for status in (401, 429):
        retried = record(api, pid, refusal(status=status))
        assert retried.status_code == 422, retried.text
        assert retried.json()["errors"][0]["field"] == "status"
    for bad in ({"status": 503}, {"reason": ""}, {"reason": "   "}, {"key": "a key"}):
        assert record(api, pid, refusal(**bad)).status_code == 422, bad
    assert record(api, pid, refusal(instruction={"state": "block", "x": 1})).status_code == 422
    assert record(api, pid, refusal(typed_at="2026-12-16T10:00:00")).status_code == 422
    assert open_entries(api, pid) == []


def test_dismissal_needs_a_reason_and_happens_once(api: ApiClient, study_id: int) -> None:
    pid = _participant(api, study_id)
    other = _participant(api, study_id)
    entry = record(api, pid, refusal()).json()
    version = api.session(pid)["version"]
    assert dismiss(api, pid, entry["id"], "").status_code == 422
    assert dismiss(api, pid, entry["id"], "  ").status_code == 422
    assert dismiss(api, other, entry["id"], "not theirs").status_code == 404
    assert dismiss(api, pid, 9999, "unknown").status_code == 404
    done = dismiss(api, pid, entry["id"], "the ball hit the wall; not a throw")
    assert done.status_code == 200, done.text
    body = done.json()
    assert (body["resolution"], body["dismiss_reason"]) == (
        "dismissed",
        "the ball hit the wall; not a throw",
    )
    assert body["closed_at"] is not None
    twice = dismiss(api, pid, entry["id"], "again")
    assert twice.status_code == 409
    assert twice.headers["content-type"] == "application/problem+json"
    assert open_entries(api, pid) == []
    assert api.session(pid)["version"] == version


def test_a_re_entry_stores_the_throw_and_closes_the_refusal_together(
    api: ApiClient, study_id: int
) -> None:
    pid = _participant(api, study_id)
    entry = record(api, pid, refusal(robot_base_position_m=0.2)).json()
    session = api.session(pid)
    body = {
        "landing_distance_m": 0.7,
        "robot_base_position_m": 0.2,
        "resolves_refused_entry_id": entry["id"],
    }
    stored = submit(api, pid, body, f'"{session["version"]}"')
    assert stored.status_code == 201, stored.text
    demo = stored.json()["demonstration"]
    assert (demo["landing_distance_m"], demo["robot_base_position_m"]) == (0.7, 0.2)
    assert stored.json()["version"] == session["version"] + 1
    assert open_entries(api, pid) == []
    # Dealt with: neither a second re-entry nor a dismissal goes through, and nothing is stored.
    again = submit(api, pid, body)
    assert again.status_code == 409, again.text
    assert dismiss(api, pid, entry["id"], "late").status_code == 409
    assert len(api.demonstrations(pid)) == 1
    exported = api.export(study_id)["participants"][0]["refused_entries"]
    assert [(e["resolution"], e["demonstration_id"]) for e in exported] == [
        ("re-entered", demo["id"])
    ]


def test_a_re_entry_of_another_participants_refusal_stores_nothing(
    api: ApiClient, study_id: int
) -> None:
    pid = _participant(api, study_id)
    other = _participant(api, study_id)
    entry = record(api, other, refusal()).json()
    body = {"landing_distance_m": 0.7, "resolves_refused_entry_id": entry["id"]}
    refused = submit(api, pid, body)
    assert refused.status_code == 404, refused.text
    assert api.demonstrations(pid) == []
    assert [e["id"] for e in open_entries(api, other)] == [entry["id"]]


def test_the_export_keeps_open_and_dismissed_refusals(api: ApiClient, study_id: int) -> None:
    pid = _participant(api, study_id)
    kept = record(api, pid, refusal("k1")).json()
    gone = record(api, pid, refusal("k2", landing_distance_m=None, status=409)).json()
    assert dismiss(api, pid, gone["id"], "typed twice").status_code == 200
    (participant,) = api.export(study_id)["participants"]
    entries = {e["key"]: e for e in participant["refused_entries"]}
    assert entries["k1"]["id"] == kept["id"]
    assert entries["k1"]["resolution"] is None
    assert entries["k1"]["instruction"]["target_interval"] == 2
    assert (entries["k2"]["resolution"], entries["k2"]["dismiss_reason"]) == (
        "dismissed",
        "typed twice",
    )
    assert entries["k2"]["landing_distance_m"] is None
