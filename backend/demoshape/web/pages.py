"""The built frontend (``frontend/dist``): the dashboard at ``/``, the questionnaire page.

``npm run build`` in ``frontend/`` (``make run`` does it) writes ``frontend/dist``. The pages
are read from ``DEMOSHAPE_FRONTEND_DIR`` when set, else from the copy a wheel carries inside
this package (setup.py puts it there), else from the checkout's ``frontend/dist``. When they are
missing the pages answer 503 with the command that builds them; the API is unaffected.
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

from fastapi import APIRouter, FastAPI, Request
from fastapi import Path as PathParam
from fastapi.responses import FileResponse, HTMLResponse, Response

from demoshape.settings import Settings

_PACKAGED = Path(__file__).resolve().parent / "frontend"
# backend/demoshape/web/pages.py -> the repository root is three levels above ``web``.
_CHECKOUT = Path(__file__).resolve().parents[3] / "frontend" / "dist"
_DEFAULT = _PACKAGED if _PACKAGED.is_dir() else _CHECKOUT

_MISSING = """<!doctype html>
<html lang="en"><head><meta charset="utf-8"><title>Frontend not built</title></head>
<body>
<h1>The frontend is not built</h1>
<p>Run <code>make run</code> to build the frontend (or <code>npm ci &amp;&amp; npm run build</code>
in <code>frontend/</code>), then reload this page.</p>
<p>The API is available: <a href="/docs">API docs</a>.</p>
</body></html>
"""

Token = Annotated[str, PathParam(min_length=1, max_length=64)]


def frontend_dir(settings: Settings) -> Path:
    """The built frontend: ``settings.frontend_dir``, else the package's or the checkout's."""
    return settings.frontend_dir or _DEFAULT


def _page(request: Request, name: str) -> Response:
    page = frontend_dir(request.app.state.settings) / name
    if not page.is_file():
        return HTMLResponse(_MISSING, status_code=503, headers={"Cache-Control": "no-store"})
    return FileResponse(page, media_type="text/html", headers={"Cache-Control": "no-cache"})


router = APIRouter(include_in_schema=False)


@router.get("/", response_class=HTMLResponse)
def dashboard(request: Request) -> Response:
    """The experimenter dashboard."""
    return _page(request, "index.html")


@router.get("/questionnaire/{token}", response_class=HTMLResponse)
def questionnaire_page(request: Request, token: Token) -> Response:
    """The participant's questionnaire page (it reads its token from the URL)."""
    return _page(request, "questionnaire.html")


@router.get("/assets/{name}")
def asset(
    request: Request,
    name: Annotated[str, PathParam(max_length=200, pattern=r"^[A-Za-z0-9._-]+$")],
) -> Response:
    """A built, content-hashed asset (cached for a year)."""
    assets = (frontend_dir(request.app.state.settings) / "assets").resolve()
    path = (assets / name).resolve()
    if name.startswith(".") or path.parent != assets or not path.is_file():
        return Response("not found", status_code=404, media_type="text/plain")
    return FileResponse(path, headers={"Cache-Control": "public, max-age=31536000, immutable"})


def install(app: FastAPI) -> None:
    """Serve the pages and assets (after the API routes)."""
    app.include_router(router)
