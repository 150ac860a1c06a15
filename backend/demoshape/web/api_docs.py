"""``/docs``: Swagger UI from the app's own files, under a policy without inline script.

FastAPI's own page loads Swagger UI from a CDN and starts it with an inline script; this one
takes the files the ``fastapi-offline`` package ships (Swagger UI's bundle, its stylesheet, a
favicon) and starts it from ``/docs/swagger-init.js``, so the page reaches no other host and
runs under ``default-src 'self'`` with data: images (Swagger UI's icons) as the one addition.
ReDoc is off. The price: Swagger UI's version is the package's, updated with it, and the
online validator badge is off (it would send the document's URL to another host).
"""

from __future__ import annotations

from importlib.resources import files
from pathlib import Path
from typing import Annotated, Literal

from fastapi import APIRouter, FastAPI, Request
from fastapi import Path as PathParam
from fastapi.responses import FileResponse, HTMLResponse, Response

from demoshape.web.security_headers import CONTENT_SECURITY_POLICY

_ASSETS = Path(str(files("fastapi_offline") / "static"))
_PREFIX = "/docs/assets"

DOCS_POLICY = CONTENT_SECURITY_POLICY.replace(
    "default-src 'self';", "default-src 'self'; img-src 'self' data:;"
)
"""``/docs``'s policy: the common one, plus data: images."""

_INIT = """\
window.ui = SwaggerUIBundle({
  url: "/openapi.json",
  dom_id: "#swagger-ui",
  layout: "BaseLayout",
  deepLinking: true,
  showExtensions: true,
  showCommonExtensions: true,
  validatorUrl: null,
  presets: [SwaggerUIBundle.presets.apis, SwaggerUIBundle.SwaggerUIStandalonePreset],
});
"""

_PAGE = f"""<!doctype html>
<html lang="en">
<head>
<meta charset="utf-8">
<title>{{title}} - API docs</title>
<link rel="icon" type="image/png" href="{_PREFIX}/favicon.png">
<link rel="stylesheet" href="{_PREFIX}/swagger-ui.css">
</head>
<body>
<div id="swagger-ui"></div>
<script src="{_PREFIX}/swagger-ui-bundle.js"></script>
<script src="/docs/swagger-init.js"></script>
</body>
</html>
"""

AssetName = Literal["swagger-ui-bundle.js", "swagger-ui.css", "favicon.png"]

router = APIRouter(include_in_schema=False)


@router.get("/docs", response_class=HTMLResponse)
def docs(request: Request) -> HTMLResponse:
    """The Swagger UI page of the API."""
    page = _PAGE.format(title=request.app.title)
    return HTMLResponse(page, headers={"Content-Security-Policy": DOCS_POLICY})


@router.get("/docs/swagger-init.js")
def swagger_init() -> Response:
    """The script that starts Swagger UI on ``/openapi.json``."""
    return Response(_INIT, media_type="text/javascript", headers={"Cache-Control": "no-cache"})


@router.get(_PREFIX + "/{name}")
def asset(name: Annotated[AssetName, PathParam()]) -> FileResponse:
    """One of Swagger UI's files (revalidated: their names carry no version)."""
    return FileResponse(_ASSETS / name, headers={"Cache-Control": "no-cache"})


def install(app: FastAPI) -> None:
    """Serve ``/docs`` and its files."""
    app.include_router(router)
