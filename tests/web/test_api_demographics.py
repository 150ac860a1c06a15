"""Demographics typed at enrolment come out again: in the enrolment's answer, the participant's
answer and the JSON export (documented in the OpenAPI document); the CSV exports, the listing
and the questionnaire link keep to the pseudonymous data. Erasure takes them (see
test_api_erasure.py)."""

from __future__ import annotations

from typing import Any

from demoshape.client import ApiClient, paths
from demoshape.web.openapi_document import document

TYPED = {
    "age_bracket": "25-34",
    "gender": "woman",
    "coding_experience": "some",
    "ball_throwing_experience": "none",
}
NOT_GIVEN = dict.fromkeys(TYPED)


def _exported(api: ApiClient, study_id: int) -> dict[str, Any]:
    return {p["code"]: p for p in api.export(study_id)["participants"]}


def test_demographics_come_out_of_the_api_and_the_json_export(
    api: ApiClient, study_id: int
) -> None:
    typed = api.enrol(study_id, demographics=TYPED)
    partly = api.enrol(study_id, demographics={"gender": "man"})
    none = api.enrol(study_id)
    assert typed["demographics"] == TYPED
    assert api.participant(typed["id"])["demographics"] == TYPED
    assert api.participant(partly["id"])["demographics"] == NOT_GIVEN | {"gender": "man"}
    assert api.participant(none["id"])["demographics"] is None
    exported = _exported(api, study_id)
    assert exported[typed["code"]]["demographics"] == TYPED
    assert exported[partly["code"]]["demographics"] == NOT_GIVEN | {"gender": "man"}
    assert exported[none["code"]]["demographics"] is None


def test_the_pseudonymous_answers_hold_no_demographics(api: ApiClient, study_id: int) -> None:
    participant = api.enrol(study_id, demographics=TYPED | {"gender": "quokka-x7"})
    assert all("demographics" not in p for p in api.participants(study_id))
    for fmt in ("csv", "questionnaire"):
        assert "quokka-x7" not in api.export(study_id, fmt)
    token = paths.questionnaire_token(participant["questionnaire_url"])
    assert "quokka-x7" not in str(api.questionnaire(token))


def test_the_openapi_document_describes_them() -> None:
    openapi = document()
    schemas = openapi["components"]["schemas"]
    assert "demographics" in schemas["ParticipantDetailOut"]["required"]
    assert set(schemas["DemographicsOut"]["properties"]) == set(TYPED)
    for path, method, status in (
        ("/api/participants/{participant_id}", "get", "200"),
        ("/api/studies/{study_id}/participants", "post", "201"),
    ):
        answer = openapi["paths"][path][method]["responses"][status]["content"]
        assert answer["application/json"]["schema"] == {
            "$ref": "#/components/schemas/ParticipantDetailOut"
        }
