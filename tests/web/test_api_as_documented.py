"""Requests the OpenAPI document calls valid are answered as it says: an ETag without its quotes,
an integer sent as ``3.0``, a protocol replaced from a preset; and what the server's state refuses
is a conflict (409, 404), answered before the body or the precondition are looked at."""

from __future__ import annotations

from fastapi.testclient import TestClient

from demoshape.client import ApiClient

BAD_PROTOCOL = {"protocol": {"name": "incomplete"}}


def test_an_etag_without_its_quotes_is_the_same_version(api: ApiClient, study_id: int) -> None:
    pid = int(api.enrol(study_id)["id"])
    etag = api.raw.session(pid).headers["ETag"]
    assert etag == '"0"'
    paused = api.raw.pause(pid, if_match="0")
    assert paused.status_code == 200, paused.text
    stale = api.raw.resume(pid, if_match="0")
    assert stale.status_code == 412, stale.text


def test_a_step_the_state_refuses_is_a_conflict_whatever_its_precondition(
    api: ApiClient, study_id: int
) -> None:
    pid = int(api.enrol(study_id)["id"])
    assert api.raw.withdraw(pid, "asked to stop").status_code == 200
    # The session is withdrawn: a pause would be refused without If-Match, so its stale
    # If-Match is ignored (RFC 9110, 13.2.1) and the answer says why.
    refused = api.raw.pause(pid, if_match='"0"')
    assert refused.status_code == 409, refused.text
    assert "withdrawn" in refused.json()["detail"]


def test_an_integer_may_come_as_a_float_without_fraction(
    client: TestClient, api: ApiClient, study_id: int
) -> None:
    pid = int(
        api.enrol(
            study_id,
            condition_order=["active", "natural"],
            task_order=["forward", "backward"],
            override_reason="active first",
        )["id"]
    )
    step = next(s["index"] for s in api.session(pid)["steps"] if s["kind"] == "block")
    shown = client.post(f"/api/participants/{pid}/briefings", json={"step_index": float(step)})
    assert shown.status_code == 201, shown.text
    for refused in (str(step), True, step + 0.5):
        answer = client.post(f"/api/participants/{pid}/briefings", json={"step_index": refused})
        assert answer.status_code == 422, answer.text


def test_a_protocol_is_replaced_from_a_preset(client: TestClient, study_id: int) -> None:
    replaced = client.put(
        f"/api/studies/{study_id}/protocol", json={"preset": "paper-ballthrow-adaptive"}
    )
    assert replaced.status_code == 200, replaced.text
    assert replaced.json()["protocol"]["planner"]["kind"] == "adaptive"
    assert replaced.json()["protocol_version"] == 2
    both = {"preset": "paper-ballthrow", "protocol": replaced.json()["protocol"]}
    assert client.put(f"/api/studies/{study_id}/protocol", json=both).status_code == 422


def test_an_unknown_or_frozen_study_refuses_its_protocol_whatever_the_body(
    client: TestClient, api: ApiClient, study_id: int
) -> None:
    missing = client.put("/api/studies/999999/protocol", json=BAD_PROTOCOL)
    assert missing.status_code == 404, missing.text
    assert client.put(f"/api/studies/{study_id}/protocol", json=BAD_PROTOCOL).status_code == 422
    api.enrol(study_id)
    frozen = client.put(f"/api/studies/{study_id}/protocol", json=BAD_PROTOCOL)
    assert frozen.status_code == 409, frozen.text
    assert "frozen" in frozen.json()["detail"]
