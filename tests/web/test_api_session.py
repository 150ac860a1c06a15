"""Session rules over the API: auth, idempotency, state conflicts, corrections, questionnaire."""

from __future__ import annotations

from collections import Counter
from typing import Any

from demoshape.client import ApiClient
from support.walk import submit, walk


def _enrol(api: ApiClient, study_id: int, **body: Any) -> dict[str, Any]:
    response = api.raw.enrol(study_id, **body)
    assert response.status_code == 201, response.text
    result: dict[str, Any] = response.json()
    return result


def _into_block(api: ApiClient, study_id: int) -> int:
    pid = int(_enrol(api, study_id)["id"])
    assert api.raw.end_familiarisation(pid).status_code == 200
    return pid


def test_experimenter_routes_need_a_token(api: ApiClient, study_id: int) -> None:
    anonymous = api.with_headers({"Authorization": ""}).raw.study(study_id)
    assert anonymous.status_code == 401
    assert anonymous.headers["content-type"] == "application/problem+json"
    wrong = api.with_headers({"Authorization": "Bearer nope"}).raw.study(study_id)
    assert wrong.status_code == 401


def test_login_and_issued_tokens_work(api: ApiClient, study_id: int) -> None:
    bad = api.raw.login("admin", "wrong")
    assert bad.status_code == 401
    login = api.raw.login("admin", "correct horse battery")
    assert login.status_code == 201
    signed_in = api.with_headers({"Authorization": f"Bearer {login.json()['token']}"})
    assert signed_in.raw.study(study_id).status_code == 200
    issued = signed_in.create_token("script")["token"]
    assert api.with_headers({"Authorization": f"Bearer {issued}"}).raw.studies().status_code == 200


def test_the_questionnaire_token_opens_only_its_questionnaire(
    api: ApiClient, study_id: int
) -> None:
    participant = _enrol(api, study_id)
    token = participant["questionnaire_url"].rsplit("/", 1)[1]
    as_token = api.with_headers({"Authorization": f"Bearer {token}"})
    assert as_token.raw.participant(participant["id"]).status_code == 401
    page = api.with_headers({"Authorization": ""}).questionnaire(token)
    assert [item["id"] for item in page["items"]] == participant["questionnaire_order"]
    assert page["open"] is False
    answers = dict.fromkeys(participant["questionnaire_order"], 3)
    early = api.raw.submit_questionnaire(token, answers)
    assert early.status_code == 409  # not open before the first condition is over


def test_questionnaire_after_the_first_condition_once_and_complete(
    api: ApiClient, study_id: int
) -> None:
    participant = _enrol(api, study_id)
    pid = participant["id"]
    token = participant["questionnaire_url"].rsplit("/", 1)[1]
    walk(api, pid, seed=5, until="questionnaire")
    session = api.session(pid)
    done = [s for s in session["steps"] if s["complete"]]
    assert {s["condition"] for s in done if s["kind"] == "block"} == {
        participant["condition_order"][0]
    }
    blocked = api.raw.submit_demonstration(pid, {"landing_distance_m": 1.0})
    assert blocked.status_code == 409
    items = participant["questionnaire_order"]
    partial = {items[0]: 4, items[1]: 5}
    missing = api.raw.submit_questionnaire(token, partial)
    assert missing.status_code == 422
    assert missing.json()["errors"][0]["field"] == f"answers.{items[2]}"
    out_of_scale = api.raw.submit_questionnaire(token, dict.fromkeys(items, 6))
    assert out_of_scale.status_code == 422
    before = api.questionnaire(token)
    assert before["participant_code"] == participant["code"]
    assert before["open"] is True and before["answers"] is None
    answers = dict.fromkeys(items, 4)
    submitted = api.raw.submit_questionnaire(token, answers)
    assert submitted.status_code == 201
    assert api.raw.submit_questionnaire(token, answers).status_code == 409
    for after in (submitted.json(), api.questionnaire(token)):
        assert after["submitted"] is True and after["open"] is False
        assert after["participant_code"] is None
        assert after["answers"] is None and after["items"] == []
    assert api.session(pid)["state"] == "block"


def test_a_retried_submission_is_stored_once(api: ApiClient, study_id: int) -> None:
    pid = _into_block(api, study_id)
    first = submit(api, pid, 0.5, "same-key")
    again = api.raw.submit_demonstration(
        pid, {"landing_distance_m": 0.5}, idempotency_key="same-key"
    )
    assert again.status_code == 201
    assert again.headers["Idempotent-Replayed"] == "true"
    assert again.json()["demonstration"] == first["demonstration"]
    other = api.raw.submit_demonstration(
        pid, {"landing_distance_m": 0.9}, idempotency_key="same-key"
    )
    assert other.status_code == 422
    assert len(api.demonstrations(pid)) == 1


def test_the_familiarisation_rule_three_valid_in_a_row(api: ApiClient, study_id: int) -> None:
    pid = _enrol(api, study_id)["id"]
    for k, distance in enumerate([0.5, 2.0, 0.6, 0.7]):
        state = submit(api, pid, distance, f"f{k}")["state"]
        assert state == "familiarisation"
    last = submit(api, pid, 0.8, "f4")
    assert last["demonstration"]["phase"] == "familiarisation"
    assert last["state"] == "block"
    assert last["next"]["demonstration_number"] == 1


def test_pause_resume_and_withdraw(api: ApiClient, study_id: int) -> None:
    pid = _into_block(api, study_id)
    assert api.pause(pid, "break")["state"] == "paused"
    assert api.raw.pause(pid).status_code == 409
    paused = api.raw.submit_demonstration(pid, {"landing_distance_m": 1.0})
    assert paused.status_code == 409
    assert api.resume(pid)["state"] == "block"
    assert api.withdraw(pid)["state"] == "withdrawn"
    assert api.raw.resume(pid).status_code == 409
    gone = api.raw.submit_demonstration(pid, {"landing_distance_m": 1.0})
    assert gone.status_code == 409


def test_a_correction_voids_and_re_enters(api: ApiClient, study_id: int) -> None:
    pid = _into_block(api, study_id)
    typo = submit(api, pid, 0.35, "t1")["demonstration"]
    no_reason = api.raw.correct_demonstration(pid, typo["id"], "", {"landing_distance_m": 1.35})
    assert no_reason.status_code == 422
    fixed = api.raw.correct_demonstration(
        pid, typo["id"], "typed 0.35 for 1.35", {"landing_distance_m": 1.35}
    )
    assert fixed.status_code == 201, fixed.text
    replacement = fixed.json()["demonstration"]
    assert replacement["replaces_id"] == typo["id"]
    assert replacement["interval"] == 5
    assert fixed.json()["next"]["counts"] == [0, 0, 0, 0, 0, 1]
    history = api.demonstrations(pid)
    assert [d["landing_distance_m"] for d in history] == [0.35, 1.35]
    assert history[0]["void_reason"] == "typed 0.35 for 1.35"
    assert api.raw.correct_demonstration(pid, typo["id"], "again").status_code == 409


def test_unknown_ids_are_404(api: ApiClient, study_id: int) -> None:
    assert api.raw.session(999).status_code == 404
    assert api.raw.enrol(999).status_code == 404
    assert api.raw.export(999, "csv").status_code == 404
    pid = _into_block(api, study_id)
    missing = api.raw.correct_demonstration(pid, 999, "x")
    assert missing.status_code == 404


def test_counterbalancing_stays_balanced_among_those_taking_part(
    api: ApiClient, study_id: int
) -> None:
    orders = [_enrol(api, study_id) for _ in range(4)]
    cells = Counter((tuple(p["condition_order"]), tuple(p["task_order"])) for p in orders)
    assert len(cells) == 4
    api.withdraw(orders[0]["id"])
    replacement = _enrol(api, study_id)
    assert replacement["condition_order"] == orders[0]["condition_order"]
    assert replacement["task_order"] == orders[0]["task_order"]


def test_an_override_needs_a_reason_and_a_real_order(api: ApiClient, study_id: int) -> None:
    order = {"condition_order": ["active", "natural"], "task_order": ["backward", "forward"]}
    assert api.raw.enrol(study_id, **order).status_code == 422
    wrong = {**order, "condition_order": ["active", "active"], "override_reason": "x"}
    assert api.raw.enrol(study_id, **wrong).status_code == 422
    chosen = _enrol(api, study_id, **order, override_reason="robot only reaches one side")
    assert chosen["condition_order"] == ["active", "natural"]
    assert chosen["override_reason"] == "robot only reaches one side"


def test_the_protocol_freezes_at_the_first_enrolment(api: ApiClient, study_id: int) -> None:
    protocol = api.study(study_id)["protocol"]
    protocol["demonstrations_per_block"] = 6
    protocol["planner"]["checksum"] = None
    replaced = api.raw.replace_protocol(study_id, protocol)
    assert replaced.status_code == 200, replaced.text
    assert replaced.json()["protocol_version"] == 2
    _enrol(api, study_id)
    again = api.raw.replace_protocol(study_id, protocol)
    assert again.status_code == 409


def test_a_custom_protocol_with_clamped_travel(api: ApiClient) -> None:
    protocol = api.create_study("paper-ballthrow")["protocol"]
    protocol["planner"]["checksum"] = None
    protocol["geometry"]["travel_min"] = -0.2
    protocol["geometry"]["travel_max"] = 0.2
    protocol["conditions"] = ["active"]
    protocol["questionnaire"] = None
    created = api.raw.create_study(protocol=protocol)
    assert created.status_code == 201, created.text
    pid = _into_block(api, created.json()["id"])
    instruction = api.session(pid)["next"]
    assert -0.2 <= instruction["base_position_m"] <= 0.2
    if instruction["clamped"]:
        assert abs(instruction["base_position_m"]) == 0.2
