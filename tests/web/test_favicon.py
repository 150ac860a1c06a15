"""The icon: the pages link it, and the server answers the browser's own ``/favicon.ico``."""

from __future__ import annotations

from pathlib import Path

from fastapi.testclient import TestClient

from demoshape.web.app import create_app
from support.api import settings_for

ROOT = Path(__file__).resolve().parents[2]


def test_the_icon_is_served_from_the_built_frontend(tmp_path: Path) -> None:
    built = tmp_path / "dist"
    built.mkdir()
    (built / "favicon.svg").write_text("<svg xmlns='http://www.w3.org/2000/svg'/>")
    settings = settings_for(tmp_path).model_copy(update={"frontend_dir": built})
    with TestClient(create_app(settings)) as client:
        for path in ("/favicon.ico", "/favicon.svg"):
            response = client.get(path)
            assert response.status_code == 200, path
            assert response.headers["content-type"] == "image/svg+xml"
            assert response.text.startswith("<svg")
        (built / "favicon.svg").unlink()
        assert client.get("/favicon.ico").status_code == 404


def test_the_pages_link_the_icon_of_the_frontend() -> None:
    assert (ROOT / "frontend" / "public" / "favicon.svg").is_file()
    for page in ("index.html", "questionnaire.html"):
        html = (ROOT / "frontend" / page).read_text()
        assert '<link rel="icon" href="/favicon.svg" type="image/svg+xml" />' in html
