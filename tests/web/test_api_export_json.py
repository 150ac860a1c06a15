"""The JSON export as the OpenAPI document types it (StudyExportOut): a study with every kind of
record (demographics, an answered and excluded questionnaire, briefings, steps, a voided
throw, a refused entry) exports a file the model takes whole, and the document says so."""

from __future__ import annotations

import json
from typing import Any

from demoshape.client import ApiClient, paths
from demoshape.web.export_schemas import StudyExportOut
from demoshape.web.openapi_document import document
from support.walk import submit, walk

DEMOGRAPHICS = {
    "age_bracket": "25-34",
    "gender": "woman",
    "coding_experience": "some",
    "ball_throwing_experience": "none",
}


def _answered(api: ApiClient, study_id: int) -> int:
    pid = int(api.enrol(study_id, demographics=DEMOGRAPHICS)["id"])
    walk(api, pid, seed=4, until="questionnaire")
    participant = api.participant(pid)
    token = paths.questionnaire_token(participant["questionnaire_url"])
    answers = dict.fromkeys(participant["questionnaire_order"], 3)
    assert api.raw.submit_questionnaire(token, answers).status_code == 201
    assert api.raw.exclude_answer(pid, "answered for someone else").status_code == 201
    return pid


def _interrupted(api: ApiClient, study_id: int) -> int:
    pid = int(api.enrol(study_id)["id"])
    walk(api, pid, seed=5, stop_after=3)
    session = api.session(pid)
    step = session["current_step"]["index"]
    stored = submit(api, pid, 0.8, "export-throw")["demonstration"]
    voided = api.raw.correct_demonstration(pid, stored["id"], "typed the wrong value")
    assert voided.status_code == 201, voided.text
    assert api.raw.pause(pid, "the participant needs a break").status_code == 200
    assert api.raw.resume(pid).status_code == 200
    blocks = [s["index"] for s in api.session(pid)["steps"] if s["kind"] == "block"]
    assert api.raw.record_briefing(pid, blocks[0]).status_code == 201
    refused = {
        "key": "export-refused",
        "landing_distance_m": 0.7,
        "robot_base_position_m": 0.35,
        "instruction": {"state": "block", "step_index": step},
        "station": "station A",
        "status": 412,
        "reason": "the session changed",
        "typed_at": "2026-12-16T10:00:00Z",
    }
    assert api.raw.record_refused_entry(pid, refused).status_code == 201
    return pid


def test_a_study_with_every_kind_of_record_exports_as_documented(
    api: ApiClient, study_id: int
) -> None:
    answered, interrupted = _answered(api, study_id), _interrupted(api, study_id)
    raw = api.raw.export(study_id, "json")
    assert raw.status_code == 200, raw.text
    exported = StudyExportOut.model_validate_json(raw.content)
    people = {p.id: p for p in exported.participants}
    assert people[answered].demographics is not None
    questionnaire = people[answered].questionnaire
    assert questionnaire is not None and questionnaire.excluded
    assert [d.reason for d in questionnaire.exclusions] == ["answered for someone else"]
    assert people[answered].e_dev
    shown = people[interrupted]
    assert [e.kind for e in shown.events][-2:] == ["pause", "resume"]
    assert [d.void_reason for d in shown.demonstrations if d.voided_at] == ["typed the wrong value"]
    assert [r.key for r in shown.refused_entries] == ["export-refused"]
    assert len(shown.briefings_shown) == 1
    # The model names every key the file has, in the file's order.
    assert json.dumps(json.loads(raw.content)) == json.dumps(json.loads(exported.model_dump_json()))


def test_the_document_types_the_json_export_and_the_analysis() -> None:
    spec: dict[str, Any] = document()
    routes = spec["paths"]
    export = routes["/api/studies/{study_id}/export"]["get"]["responses"]["200"]["content"]
    assert export["application/json"]["schema"] == {"$ref": "#/components/schemas/StudyExportOut"}
    assert {"text/csv; charset=utf-8", "application/zip"} <= set(export)
    analysis = routes["/api/studies/{study_id}/analysis"]["get"]["responses"]["200"]["content"]
    assert analysis["application/json"]["schema"] == {
        "$ref": "#/components/schemas/StudyAnalysisOut"
    }
    schemas = spec["components"]["schemas"]
    assert schemas["StudyExportOut"]["additionalProperties"] is False
    assert schemas["StudyAnalysisOut"]["additionalProperties"] is False
