"""Studies renamed and archived (``PATCH /api/studies/{id}``), their names (unique, not all
digits, numbered defaults) and their participants' counts, on SQLite and PostgreSQL."""

from __future__ import annotations

from typing import Any

from fastapi.testclient import TestClient

from demoshape.client import ApiClient, bearer, paths
from demoshape.services import users
from support.walk import walk

PRESET_NAME = "Shaping imbalance into balance: forward and backward ball-throwing"


def _experimenter(client: TestClient) -> ApiClient:
    users.add(client.app.state.context, "station", "a long enough password", "experimenter")
    token = ApiClient(client).login("station", "a long enough password")["token"]
    return ApiClient(client, headers=bearer(token))


def _field_errors(body: dict[str, Any]) -> set[str]:
    return {e["field"] for e in body.get("errors") or []}


def test_an_experimenter_renames_a_study_keeping_its_protocol(
    client: TestClient, api: ApiClient, study_id: int
) -> None:
    before = api.study(study_id)
    renamed = _experimenter(client).update_study(study_id, name="  Pilot, March  ")
    assert renamed["name"] == "Pilot, March"
    assert api.study(study_id)["name"] == "Pilot, March"
    for key in ("protocol_version", "protocol_checksum", "protocol", "created_at"):
        assert renamed[key] == before[key]
    assert renamed["archived"] is False and renamed["archived_at"] is None


def test_an_archived_study_is_kept_hidden_and_refuses_enrolment(
    client: TestClient, api: ApiClient, study_id: int
) -> None:
    enrolled = api.enrol(study_id)
    other = api.create_study("paper-ballthrow")["id"]
    archived = _experimenter(client).update_study(study_id, archived=True)
    assert archived["archived"] is True and archived["archived_at"] is not None
    assert [s["id"] for s in api.studies()] == [other]
    assert [s["id"] for s in api.studies(include_archived=True)] == [study_id, other]
    refused = api.raw.enrol(study_id)
    assert refused.status_code == 409
    assert refused.headers["content-type"] == "application/problem+json"
    assert "archived" in refused.json()["detail"]
    assert [p["id"] for p in api.participants(study_id)] == [enrolled["id"]]
    assert api.session(enrolled["id"])["state"] == "familiarisation"
    assert api.study(study_id)["participants"]["enrolled"] == 1

    again = api.update_study(study_id, archived=True)
    assert again["archived_at"] == archived["archived_at"]
    assert api.update_study(study_id, archived=False)["archived"] is False
    assert api.raw.enrol(study_id).status_code == 201
    assert [s["id"] for s in api.studies()] == [study_id, other]


def test_a_study_is_never_deleted(client: TestClient, study_id: int) -> None:
    assert client.delete(paths.study(study_id)).status_code == 405
    assert client.get(paths.study(study_id)).status_code == 200


def test_studies_made_without_a_name_get_numbered_defaults(api: ApiClient) -> None:
    names = [api.create_study("paper-ballthrow")["name"] for _ in range(3)]
    assert names == [PRESET_NAME, f"{PRESET_NAME} (2)", f"{PRESET_NAME} (3)"]
    named = api.create_study("paper-ballthrow", name="Spring")
    assert named["name"] == "Spring"


def test_a_duplicate_name_is_a_conflict_on_creation_and_rename(
    api: ApiClient, study_id: int
) -> None:
    api.create_study("paper-ballthrow", name="Spring")
    other = api.create_study("paper-ballthrow", name="Autumn")["id"]
    created = api.raw.create_study("paper-ballthrow", name="Spring")
    assert created.status_code == 409, created.text
    assert "Spring" in created.json()["detail"]
    renamed = api.raw.update_study(other, name="Spring ")
    assert renamed.status_code == 409, renamed.text
    assert api.study(other)["name"] == "Autumn"
    assert api.update_study(other, name="Autumn")["name"] == "Autumn"
    assert len(api.studies()) == 3


def test_an_all_digit_name_is_refused_with_the_field(api: ApiClient, study_id: int) -> None:
    created = api.raw.create_study("paper-ballthrow", name="2024")
    assert created.status_code == 422
    assert _field_errors(created.json()) == {"name"}
    renamed = api.raw.update_study(study_id, name=" 7 ")
    assert renamed.status_code == 422
    assert _field_errors(renamed.json()) == {"name"}
    assert api.study(study_id)["name"] == PRESET_NAME
    assert api.update_study(study_id, name="2024 pilot")["name"] == "2024 pilot"


def test_a_patch_needs_a_field_and_only_known_ones(
    client: TestClient, api: ApiClient, study_id: int
) -> None:
    for body in ({}, {"archived": "yes"}, {"name": ""}, {"protocol": {}}, {"name": "   "}):
        response = client.patch(paths.study(study_id), json=body)
        assert response.status_code == 422, (body, response.text)
    assert api.raw.update_study(999, name="x").status_code == 404
    assert api.study(study_id)["name"] == PRESET_NAME


def test_the_listing_counts_enrolled_done_and_withdrawn(api: ApiClient, study_id: int) -> None:
    assert api.study(study_id)["participants"] == {"enrolled": 0, "done": 0, "withdrawn": 0}
    done, withdrawn, _ = (api.enrol(study_id)["id"] for _ in range(3))
    walk(api, done, seed=3)
    api.withdraw(withdrawn, "felt unwell")
    counts = {"enrolled": 3, "done": 1, "withdrawn": 1}
    assert api.study(study_id)["participants"] == counts
    assert [s["participants"] for s in api.studies()] == [counts]
