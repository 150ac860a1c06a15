"""Request logs: one JSON line per request, with the route's template and no participant data."""

from __future__ import annotations

import json
import logging
from pathlib import Path
from typing import Any

import httpx
import pytest
from fastapi.testclient import TestClient

from demoshape.client import ApiClient, paths
from demoshape.services import questionnaire
from support.api import TOKEN
from support.server import Server
from support.walk import walk

FIELDS = {"time", "request_id", "method", "route", "status", "duration_ms"}


def _log_lines(text: str) -> list[dict[str, Any]]:
    """Every line of ``text`` as JSON (fails on a line that is not)."""
    return [json.loads(line) for line in text.splitlines()]


def test_each_request_is_one_json_line_without_participant_data(
    client: TestClient, api: ApiClient, study_id: int, capsys: pytest.CaptureFixture[str]
) -> None:
    enrolled = api.enrol(study_id)
    pid, code = enrolled["id"], enrolled["code"]
    token = enrolled["questionnaire_url"].rsplit("/", 1)[1]
    capsys.readouterr()

    assert api.with_headers({"Authorization": ""}).raw.questionnaire(token).is_success
    page = client.get(f"/questionnaire/{token}")  # 503 when the frontend is not built
    early = api.raw.submit_questionnaire(token, {"q1": 3})
    assert early.status_code in (409, 422)
    submitted = api.raw.submit_demonstration(
        pid, {"landing_distance_m": 0.8765}, idempotency_key="key-4242"
    )
    assert submitted.status_code == 201
    walk(api, pid, seed=3, stop_after=3)
    api.request("GET", paths.export(study_id), params={"format": "csv", "code": code})
    api.with_headers({"Authorization": "Bearer wrong-secret-77"}).raw.study(study_id)
    client.get(f"/no/such/page/{token}")
    err = capsys.readouterr().err

    lines = _log_lines(err)
    assert len(lines) == 4 + 2 * 3 + 3  # the walk reads the session before each throw
    assert all(set(line) == FIELDS for line in lines)
    assert len({line["request_id"] for line in lines}) == len(lines)
    assert submitted.headers["x-request-id"] in {line["request_id"] for line in lines}
    routes = [(line["method"], line["route"], line["status"]) for line in lines]
    assert routes[:4] == [
        ("GET", "/api/questionnaire/{token}", 200),
        ("GET", "/questionnaire/{token}", page.status_code),
        ("POST", "/api/questionnaire/{token}", early.status_code),
        ("POST", "/api/participants/{participant_id}/demonstrations", 201),
    ]
    assert routes[-3:] == [
        ("GET", "/api/studies/{study_id}/export", 200),
        ("GET", "/api/studies/{study_id}", 401),
        ("GET", None, 404),
    ]
    for secret in (token, code, "0.8765", "key-4242", "wrong-secret", TOKEN, "format", "csv"):
        assert secret not in err


def test_the_server_writes_json_lines_and_no_access_log(tmp_path: Path) -> None:
    server = Server(tmp_path)
    server.start()
    try:
        assert httpx.get(f"{server.url}{paths.HEALTH}", params={"probe": "1"}).status_code == 200
    finally:
        server.stop()
    log = (tmp_path / "server.log").read_text()
    requests = _log_lines("\n".join(line for line in log.splitlines() if line.startswith("{")))
    assert {(r["route"], r["status"]) for r in requests} == {("/api/health", 200)}
    assert "HTTP/1.1" not in log  # uvicorn's access log is off
    assert "probe" not in log


def test_an_unexpected_error_logs_the_route_template_never_the_path(
    client: TestClient,
    api: ApiClient,
    study_id: int,
    monkeypatch: pytest.MonkeyPatch,
    caplog: pytest.LogCaptureFixture,
) -> None:
    token = api.enrol(study_id)["questionnaire_url"].rsplit("/", 1)[1]

    def broken(context: object, token: str) -> None:
        raise RuntimeError(f"a defect while reading {token}")

    monkeypatch.setattr(questionnaire, "questionnaire", broken)
    with caplog.at_level(logging.INFO):
        response = api.with_headers({"Authorization": ""}).raw.questionnaire(token)
    assert response.status_code == 500
    errors = [r for r in caplog.records if r.name == "demoshape.web"]
    assert len(errors) == 1
    message = errors[0].getMessage()
    request_id = response.headers["x-request-id"]
    assert f"GET /api/questionnaire/{{token}} (request {request_id})" in message
    assert "RuntimeError" in message and "broken" in message  # the type and the frame
    ours = [r for r in caplog.records if r.name.startswith("demoshape")]  # not the test's httpx
    assert {r.name for r in ours} == {"demoshape.web", "demoshape.requests"}
    for record in ours:
        assert token not in record.getMessage() + str(record.exc_info) + str(record.exc_text)
        assert token not in json.dumps(getattr(record, "fields", None))
