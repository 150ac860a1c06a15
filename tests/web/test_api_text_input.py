"""Text holding U+0000 is a field error on every write route, on SQLite and PostgreSQL alike."""

from __future__ import annotations

from typing import Any

import pytest
from fastapi.testclient import TestClient

from demoshape.study.protocol import PRESETS

NUL = "before\x00after"


def _protocol_named(name: str) -> dict[str, Any]:
    body = PRESETS["paper-ballthrow"]().model_dump(mode="json")
    body["name"] = name
    return body


def _enrolled(client: TestClient, study_id: int) -> int:
    response = client.post(f"/api/studies/{study_id}/participants", json={})
    assert response.status_code == 201, response.text
    return int(response.json()["id"])


def _assert_field_error(response: Any, field: str) -> None:
    assert response.status_code == 422, response.text
    assert response.headers["content-type"].startswith("application/problem+json")
    fields = [e["field"] for e in response.json()["errors"]]
    assert any(f == field or f.endswith(f".{field}") for f in fields), fields
    assert "NUL" in response.text


@pytest.mark.parametrize(
    ("body", "field"),
    [
        ({"preset": "paper-ballthrow", "name": NUL}, "name"),
        ({"protocol": _protocol_named(NUL)}, "name"),
    ],
)
def test_a_study_named_with_nul_is_refused(
    client: TestClient, body: dict[str, Any], field: str
) -> None:
    _assert_field_error(client.post("/api/studies", json=body), field)
    assert client.get("/api/studies").json() == []


def test_enrolment_text_with_nul_is_refused(client: TestClient, study_id: int) -> None:
    path = f"/api/studies/{study_id}/participants"
    demographics = client.post(path, json={"demographics": {"gender": NUL}})
    _assert_field_error(demographics, "gender")
    override = client.post(
        path,
        json={
            "condition_order": ["active", "natural"],
            "task_order": ["forward", "backward"],
            "override_reason": NUL,
        },
    )
    _assert_field_error(override, "override_reason")
    assert client.get(path).json() == []


def test_session_reasons_with_nul_are_refused(client: TestClient, study_id: int) -> None:
    pid = _enrolled(client, study_id)
    stored = client.post(f"/api/participants/{pid}/demonstrations", json={"landing_distance_m": 1})
    assert stored.status_code == 201, stored.text
    demo = stored.json()["demonstration"]["id"]
    correction = client.post(
        f"/api/participants/{pid}/demonstrations/{demo}/correction", json={"reason": NUL}
    )
    _assert_field_error(correction, "reason")
    _assert_field_error(
        client.post(f"/api/participants/{pid}/pause", json={"reason": NUL}), "reason"
    )
    session = client.get(f"/api/participants/{pid}/session").json()
    assert session["state"] == "familiarisation"
    assert session["version"] == 1


def test_sign_in_and_token_names_with_nul_are_refused(client: TestClient) -> None:
    login = client.post("/api/auth/login", json={"username": NUL, "password": "x"})
    _assert_field_error(login, "username")
    _assert_field_error(client.post("/api/tokens", json={"name": NUL}), "name")
