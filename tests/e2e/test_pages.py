"""The pages' routes: the built files, and a clear 503 when the frontend is not built."""

from __future__ import annotations

from pathlib import Path

import pytest
from fastapi.testclient import TestClient

from demoshape.client import ApiClient
from support.api import settings_for


def test_missing_frontend_is_a_clear_503(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    from demoshape.web.app import create_app

    monkeypatch.setenv("DEMOSHAPE_FRONTEND_DIR", str(tmp_path / "nowhere"))
    with TestClient(create_app(settings_for(tmp_path))) as client:
        for path in ("/", "/questionnaire/abcdefgh12345678"):
            response = client.get(path)
            assert response.status_code == 503
            assert "run <code>make run</code> to build the frontend" in response.text.lower()
        assert client.get("/assets/index.js").status_code == 404
        assert ApiClient(client).raw.health().status_code == 200


def test_built_pages_and_assets(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    from demoshape.web.app import create_app

    dist = tmp_path / "dist"
    (dist / "assets").mkdir(parents=True)
    (dist / "index.html").write_text("<title>dashboard</title>")
    (dist / "questionnaire.html").write_text("<title>questionnaire</title>")
    (dist / "assets" / "app-1234.js").write_text("console.log(1)")
    (tmp_path / "secret.txt").write_text("no")
    monkeypatch.setenv("DEMOSHAPE_FRONTEND_DIR", str(dist))
    with TestClient(create_app(settings_for(tmp_path))) as client:
        assert "dashboard" in client.get("/").text
        assert "questionnaire" in client.get("/questionnaire/abcdefgh12345678").text
        asset = client.get("/assets/app-1234.js")
        assert asset.status_code == 200
        assert "immutable" in asset.headers["cache-control"]
        assert client.get("/assets/..%2Fsecret.txt").status_code in (404, 422)
        assert client.get("/assets/missing.js").status_code == 404
        # The API's own questionnaire route is untouched.
        assert ApiClient(client).raw.questionnaire("abcdefgh12345678").status_code == 404


def test_viz_is_off_without_a_port(tmp_path: Path) -> None:
    from demoshape.web.app import create_app

    settings = settings_for(tmp_path).model_copy(update={"viz_port": 0})
    with TestClient(create_app(settings)) as client:
        response = client.get("/viz/", follow_redirects=False)
        assert response.status_code == 503
        assert "The 3D view is off" in response.text
        # Nothing inline: the page passes the default policy.
        assert "style=" not in response.text and "<script" not in response.text
        redirect = client.get("/viz", follow_redirects=False)
        assert (redirect.status_code, redirect.headers["location"]) == (308, "/viz/")
