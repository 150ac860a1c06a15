"""The security headers on every kind of response, and /docs from the app's own files."""

from __future__ import annotations

import re
from collections.abc import Iterator
from pathlib import Path

import httpx
import pytest
from fastapi.testclient import TestClient

from demoshape.client import paths
from demoshape.web.api_docs import DOCS_POLICY
from demoshape.web.app import create_app
from demoshape.web.body_limit import MAX_BODY_BYTES
from demoshape.web.security_headers import CONTENT_SECURITY_POLICY
from support.api import AUTH, settings_for

JSON = {"Content-Type": "application/json"}


@pytest.fixture
def anonymous(tmp_path: Path) -> Iterator[TestClient]:
    """A client of a fresh SQLite app, without a token; a route that fails unexpectedly."""
    app = create_app(settings_for(tmp_path))

    def fail() -> None:
        raise RuntimeError("boom")

    app.add_api_route("/api/fails", fail)
    with TestClient(app, raise_server_exceptions=False) as client:
        yield client


def assert_secured(response: httpx.Response, policy: str = CONTENT_SECURITY_POLICY) -> None:
    """The headers every response carries; ``/api/*`` is never stored."""
    assert response.headers["content-security-policy"] == policy
    assert response.headers["x-content-type-options"] == "nosniff"
    assert response.headers["referrer-policy"] == "no-referrer"
    assert "strict-transport-security" not in response.headers
    if response.request.url.path.startswith("/api/"):
        assert response.headers.get_list("cache-control") == ["no-store"]


def test_api_answers_and_problems_carry_the_headers(anonymous: TestClient) -> None:
    answers = {
        200: anonymous.get(paths.HEALTH),
        401: anonymous.get(paths.STUDIES),
        404: anonymous.get(paths.study(987654), headers=AUTH),
        422: anonymous.post(paths.STUDIES, json={"preset": 7}, headers=AUTH),
        413: anonymous.post(paths.STUDIES, content=b"x" * (MAX_BODY_BYTES + 1), headers=JSON),
        500: anonymous.get("/api/fails"),
    }
    for status, response in answers.items():
        assert response.status_code == status, response.text
        assert_secured(response)


def test_a_413_while_streaming_carries_the_headers(anonymous: TestClient) -> None:
    def chunks() -> Iterator[bytes]:
        for _ in range(3):
            yield b" " * MAX_BODY_BYTES

    response = anonymous.post(paths.STUDIES, content=chunks(), headers=JSON | AUTH)
    assert response.status_code == 413
    assert_secured(response)


def test_pages_and_unknown_paths_carry_the_headers(anonymous: TestClient) -> None:
    for path in ("/", "/questionnaire/abcdefgh12345678", "/no/such/page", "/assets/none.js"):
        response = anonymous.get(path)
        assert response.status_code in (200, 404, 503), path
        assert_secured(response)


def test_docs_is_local_and_has_its_own_policy(anonymous: TestClient) -> None:
    page = anonymous.get("/docs")
    assert page.status_code == 200
    assert_secured(page, DOCS_POLICY)
    assert "img-src 'self' data:" in DOCS_POLICY
    assert "'unsafe-inline'" not in page.headers["content-security-policy"]
    assert not re.search(r"(https?:)?//", page.text), "the page names another host"
    assert not re.search(r"<script>|<script [^>]*>[^<]", page.text), "an inline script"
    for src in re.findall(r'(?:src|href)="([^"]+)"', page.text):
        asset = anonymous.get(src)
        assert asset.status_code == 200, src
        assert asset.content, src
    assert "SwaggerUIBundle(" in anonymous.get("/docs/swagger-init.js").text
    assert anonymous.get("/docs/assets/secret.txt").status_code == 422
    assert anonymous.get("/redoc").status_code == 404
    assert anonymous.get("/docs/oauth2-redirect").status_code == 404


def test_hsts_only_over_tls(tmp_path: Path) -> None:
    with TestClient(create_app(settings_for(tmp_path)), base_url="https://testserver") as client:
        for response in (client.get(paths.HEALTH), client.get("/"), client.get("/nowhere")):
            assert response.headers["strict-transport-security"] == "max-age=31536000"
            assert response.headers["x-content-type-options"] == "nosniff"
