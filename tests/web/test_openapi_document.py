"""The OpenAPI document the frontend's API types are generated from (``make api-types``)."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from demoshape.web.app import create_app
from support.api import settings_for

ROUTES = {
    "/api/auth/login",
    "/api/studies",
    "/api/studies/{study_id}",
    "/api/studies/{study_id}/participants",
    "/api/participants/{participant_id}/session",
    "/api/participants/{participant_id}/demonstrations",
    "/api/questionnaire/{token}",
}


def test_the_module_prints_the_apps_document_as_stable_json(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    workdir = tmp_path / "cwd"
    workdir.mkdir()
    printed = subprocess.run(
        [sys.executable, "-m", "demoshape.web.openapi_document"],
        cwd=workdir,
        capture_output=True,
        text=True,
        check=True,
        timeout=120,
    ).stdout
    document = json.loads(printed)
    assert printed == json.dumps(document, indent=2, sort_keys=True, ensure_ascii=False) + "\n"
    assert not any(workdir.iterdir()), "printing the document wrote into the working directory"
    assert set(document["paths"]) >= ROUTES
    monkeypatch.chdir(workdir)
    monkeypatch.delenv("DATABASE_URL", raising=False)
    assert document == create_app().openapi()


def test_building_the_document_opens_no_database(tmp_path: Path) -> None:
    settings = settings_for(tmp_path)
    create_app(settings).openapi()
    assert not (tmp_path / "demoshape.db").exists()
