"""OpenAPI, health, and tokens issued outside the server (the CLI's way)."""

from __future__ import annotations

from pathlib import Path

from fastapi.testclient import TestClient

from demoshape.client import ApiClient, bearer
from demoshape.services import tokens
from demoshape.services.context import open_context
from demoshape.web.app import create_app
from support.api import settings_for


def test_openapi_lists_the_contract_routes(client: TestClient, api: ApiClient) -> None:
    assert client.get("/docs").status_code == 200
    paths = client.get("/openapi.json").json()["paths"]
    for route in (
        "/api/studies",
        "/api/studies/{study_id}/participants",
        "/api/participants/{participant_id}/session",
        "/api/participants/{participant_id}/demonstrations",
        "/api/studies/{study_id}/export",
    ):
        assert route in paths
    assert api.raw.health().json()["status"] == "ok"


def test_a_token_made_outside_the_server_authenticates(
    tmp_path: Path, empty_database_url: str
) -> None:
    settings = settings_for(tmp_path, empty_database_url)
    with open_context(settings) as context:
        token = tokens.mint_for(context, None, "lab script").token
    with TestClient(create_app(settings)) as client:
        assert ApiClient(client, headers=bearer(token)).raw.studies().status_code == 200
        assert ApiClient(client).raw.studies().status_code == 401
