"""Text holding U+0000 is a field error on every write route, on SQLite and PostgreSQL alike."""

from __future__ import annotations

from typing import Any

import pytest

from demoshape.client import ApiClient
from demoshape.study.protocol import PRESETS

NUL = "before\x00after"


def _protocol_named(name: str) -> dict[str, Any]:
    body = PRESETS["paper-ballthrow"]().model_dump(mode="json")
    body["name"] = name
    return body


def _enrolled(api: ApiClient, study_id: int) -> int:
    response = api.raw.enrol(study_id)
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
    api: ApiClient, body: dict[str, Any], field: str
) -> None:
    _assert_field_error(api.raw.create_study(**body), field)
    assert api.studies() == []


def test_enrolment_text_with_nul_is_refused(api: ApiClient, study_id: int) -> None:
    demographics = api.raw.enrol(study_id, demographics={"gender": NUL})
    _assert_field_error(demographics, "gender")
    override = api.raw.enrol(
        study_id,
        condition_order=["active", "natural"],
        task_order=["forward", "backward"],
        override_reason=NUL,
    )
    _assert_field_error(override, "override_reason")
    assert api.participants(study_id) == []


def test_session_reasons_with_nul_are_refused(api: ApiClient, study_id: int) -> None:
    pid = _enrolled(api, study_id)
    stored = api.raw.submit_demonstration(pid, {"landing_distance_m": 1})
    assert stored.status_code == 201, stored.text
    demo = stored.json()["demonstration"]["id"]
    correction = api.raw.correct_demonstration(pid, demo, NUL)
    _assert_field_error(correction, "reason")
    _assert_field_error(api.raw.pause(pid, NUL), "reason")
    session = api.session(pid)
    assert session["state"] == "familiarisation"
    assert session["version"] == 1


def test_sign_in_and_token_names_with_nul_are_refused(api: ApiClient) -> None:
    login = api.raw.login(NUL, "x")
    _assert_field_error(login, "username")
    _assert_field_error(api.raw.create_token(NUL), "name")
