"""Session rules over the API: auth, idempotency, state conflicts, corrections, questionnaire."""

from __future__ import annotations

from collections import Counter
from typing import Any

from fastapi.testclient import TestClient

from web.walk import submit, walk


def _enrol(client: TestClient, study_id: int, **body: Any) -> dict[str, Any]:
    response = client.post(f"/api/studies/{study_id}/participants", json=body)
    assert response.status_code == 201, response.text
    result: dict[str, Any] = response.json()
    return result


def _into_block(client: TestClient, study_id: int) -> int:
    pid = int(_enrol(client, study_id)["id"])
    assert client.post(f"/api/participants/{pid}/familiarisation/end").status_code == 200
    return pid


def test_experimenter_routes_need_a_token(client: TestClient, study_id: int) -> None:
    anonymous = client.get(f"/api/studies/{study_id}", headers={"Authorization": ""})
    assert anonymous.status_code == 401
    assert anonymous.headers["content-type"] == "application/problem+json"
    wrong = client.get(f"/api/studies/{study_id}", headers={"Authorization": "Bearer nope"})
    assert wrong.status_code == 401


def test_login_and_issued_tokens_work(client: TestClient, study_id: int) -> None:
    bad = client.post("/api/auth/login", json={"username": "admin", "password": "wrong"})
    assert bad.status_code == 401
    login = client.post(
        "/api/auth/login", json={"username": "admin", "password": "correct horse battery"}
    )
    assert login.status_code == 201
    headers = {"Authorization": f"Bearer {login.json()['token']}"}
    assert client.get(f"/api/studies/{study_id}", headers=headers).status_code == 200
    issued = client.post("/api/tokens", json={"name": "script"}, headers=headers).json()["token"]
    assert (
        client.get("/api/studies", headers={"Authorization": f"Bearer {issued}"}).status_code == 200
    )


def test_the_questionnaire_token_opens_only_its_questionnaire(
    client: TestClient, study_id: int
) -> None:
    participant = _enrol(client, study_id)
    token = participant["questionnaire_url"].rsplit("/", 1)[1]
    as_token = {"Authorization": f"Bearer {token}"}
    assert client.get(f"/api/participants/{participant['id']}", headers=as_token).status_code == 401
    page = client.get(f"/api/questionnaire/{token}", headers={"Authorization": ""}).json()
    assert [item["id"] for item in page["items"]] == participant["questionnaire_order"]
    assert page["open"] is False
    answers = dict.fromkeys(participant["questionnaire_order"], 3)
    early = client.post(f"/api/questionnaire/{token}", json={"answers": answers})
    assert early.status_code == 409  # not open before the first condition is over


def test_questionnaire_after_the_first_condition_once_and_complete(
    client: TestClient, study_id: int
) -> None:
    participant = _enrol(client, study_id)
    pid = participant["id"]
    token = participant["questionnaire_url"].rsplit("/", 1)[1]
    walk(client, pid, seed=5, until="questionnaire")
    session = client.get(f"/api/participants/{pid}/session").json()
    done = [s for s in session["steps"] if s["complete"]]
    assert {s["condition"] for s in done if s["kind"] == "block"} == {
        participant["condition_order"][0]
    }
    blocked = client.post(
        f"/api/participants/{pid}/demonstrations", json={"landing_distance_m": 1.0}
    )
    assert blocked.status_code == 409
    items = participant["questionnaire_order"]
    partial = {items[0]: 4, items[1]: 5}
    missing = client.post(f"/api/questionnaire/{token}", json={"answers": partial})
    assert missing.status_code == 422
    assert missing.json()["errors"][0]["field"] == f"answers.{items[2]}"
    out_of_scale = client.post(
        f"/api/questionnaire/{token}", json={"answers": dict.fromkeys(items, 6)}
    )
    assert out_of_scale.status_code == 422
    answers = dict.fromkeys(items, 4)
    assert client.post(f"/api/questionnaire/{token}", json={"answers": answers}).status_code == 201
    assert client.post(f"/api/questionnaire/{token}", json={"answers": answers}).status_code == 409
    assert client.get(f"/api/participants/{pid}/session").json()["state"] == "block"


def test_a_retried_submission_is_stored_once(client: TestClient, study_id: int) -> None:
    pid = _into_block(client, study_id)
    first = submit(client, pid, 0.5, "same-key")
    url = f"/api/participants/{pid}/demonstrations"
    again = client.post(
        url, json={"landing_distance_m": 0.5}, headers={"Idempotency-Key": "same-key"}
    )
    assert again.status_code == 201
    assert again.headers["Idempotent-Replayed"] == "true"
    assert again.json()["demonstration"] == first["demonstration"]
    other = client.post(
        url, json={"landing_distance_m": 0.9}, headers={"Idempotency-Key": "same-key"}
    )
    assert other.status_code == 422
    assert len(client.get(url).json()) == 1


def test_the_familiarisation_rule_three_valid_in_a_row(client: TestClient, study_id: int) -> None:
    pid = _enrol(client, study_id)["id"]
    for k, distance in enumerate([0.5, 2.0, 0.6, 0.7]):
        state = submit(client, pid, distance, f"f{k}")["state"]
        assert state == "familiarisation"
    last = submit(client, pid, 0.8, "f4")
    assert last["demonstration"]["phase"] == "familiarisation"
    assert last["state"] == "block"
    assert last["next"]["demonstration_number"] == 1


def test_pause_resume_and_withdraw(client: TestClient, study_id: int) -> None:
    pid = _into_block(client, study_id)
    assert (
        client.post(f"/api/participants/{pid}/pause", json={"reason": "break"}).json()["state"]
        == "paused"
    )
    assert client.post(f"/api/participants/{pid}/pause").status_code == 409
    paused = client.post(
        f"/api/participants/{pid}/demonstrations", json={"landing_distance_m": 1.0}
    )
    assert paused.status_code == 409
    assert client.post(f"/api/participants/{pid}/resume").json()["state"] == "block"
    assert client.post(f"/api/participants/{pid}/withdraw").json()["state"] == "withdrawn"
    assert client.post(f"/api/participants/{pid}/resume").status_code == 409
    gone = client.post(f"/api/participants/{pid}/demonstrations", json={"landing_distance_m": 1.0})
    assert gone.status_code == 409


def test_a_correction_voids_and_re_enters(client: TestClient, study_id: int) -> None:
    pid = _into_block(client, study_id)
    typo = submit(client, pid, 0.35, "t1")["demonstration"]
    url = f"/api/participants/{pid}/demonstrations/{typo['id']}/correction"
    no_reason = client.post(url, json={"reason": "", "re_enter": {"landing_distance_m": 1.35}})
    assert no_reason.status_code == 422
    fixed = client.post(
        url, json={"reason": "typed 0.35 for 1.35", "re_enter": {"landing_distance_m": 1.35}}
    )
    assert fixed.status_code == 201, fixed.text
    replacement = fixed.json()["demonstration"]
    assert replacement["replaces_id"] == typo["id"]
    assert replacement["interval"] == 5
    assert fixed.json()["next"]["counts"] == [0, 0, 0, 0, 0, 1]
    history = client.get(f"/api/participants/{pid}/demonstrations").json()
    assert [d["landing_distance_m"] for d in history] == [0.35, 1.35]
    assert history[0]["void_reason"] == "typed 0.35 for 1.35"
    assert client.post(url, json={"reason": "again"}).status_code == 409


def test_unknown_ids_are_404(client: TestClient, study_id: int) -> None:
    assert client.get("/api/participants/999/session").status_code == 404
    assert client.post("/api/studies/999/participants").status_code == 404
    assert client.get("/api/studies/999/export?format=csv").status_code == 404
    pid = _into_block(client, study_id)
    missing = client.post(
        f"/api/participants/{pid}/demonstrations/999/correction", json={"reason": "x"}
    )
    assert missing.status_code == 404


def test_counterbalancing_stays_balanced_among_those_taking_part(
    client: TestClient, study_id: int
) -> None:
    orders = [_enrol(client, study_id) for _ in range(4)]
    cells = Counter((tuple(p["condition_order"]), tuple(p["task_order"])) for p in orders)
    assert len(cells) == 4
    client.post(f"/api/participants/{orders[0]['id']}/withdraw")
    replacement = _enrol(client, study_id)
    assert replacement["condition_order"] == orders[0]["condition_order"]
    assert replacement["task_order"] == orders[0]["task_order"]


def test_an_override_needs_a_reason_and_a_real_order(client: TestClient, study_id: int) -> None:
    order = {"condition_order": ["active", "natural"], "task_order": ["backward", "forward"]}
    url = f"/api/studies/{study_id}/participants"
    assert client.post(url, json=order).status_code == 422
    wrong = {**order, "condition_order": ["active", "active"], "override_reason": "x"}
    assert client.post(url, json=wrong).status_code == 422
    chosen = _enrol(client, study_id, **order, override_reason="robot only reaches one side")
    assert chosen["condition_order"] == ["active", "natural"]
    assert chosen["override_reason"] == "robot only reaches one side"


def test_the_protocol_freezes_at_the_first_enrolment(client: TestClient, study_id: int) -> None:
    protocol = client.get(f"/api/studies/{study_id}").json()["protocol"]
    protocol["demonstrations_per_block"] = 6
    protocol["planner"]["checksum"] = None
    replaced = client.put(f"/api/studies/{study_id}/protocol", json={"protocol": protocol})
    assert replaced.status_code == 200, replaced.text
    assert replaced.json()["protocol_version"] == 2
    _enrol(client, study_id)
    again = client.put(f"/api/studies/{study_id}/protocol", json={"protocol": protocol})
    assert again.status_code == 409


def test_a_custom_protocol_with_clamped_travel(client: TestClient) -> None:
    protocol = client.post("/api/studies", json={"preset": "paper-ballthrow"}).json()["protocol"]
    protocol["planner"]["checksum"] = None
    protocol["geometry"]["travel_min"] = -0.2
    protocol["geometry"]["travel_max"] = 0.2
    protocol["conditions"] = ["active"]
    protocol["questionnaire"] = None
    created = client.post("/api/studies", json={"protocol": protocol})
    assert created.status_code == 201, created.text
    pid = _into_block(client, created.json()["id"])
    instruction = client.get(f"/api/participants/{pid}/session").json()["next"]
    assert -0.2 <= instruction["base_position_m"] <= 0.2
    if instruction["clamped"]:
        assert abs(instruction["base_position_m"]) == 0.2
