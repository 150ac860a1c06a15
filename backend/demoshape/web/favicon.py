"""The site's icon, ``/favicon.svg`` and ``/favicon.ico``, from the built frontend.

The site's icon, ``/favicon.svg``, from the built frontend (``frontend/public`` goes into
``dist``); ``/favicon.ico``, which browsers ask for on their own, answers the same picture.

An SVG under the ``.ico`` name trades the old format for one file kept as text in the
repository; every browser the pages support reads it by its media type.
"""

from __future__ import annotations

from fastapi import APIRouter, Request
from fastapi.responses import FileResponse, Response

from demoshape.web.pages import frontend_dir

router = APIRouter(include_in_schema=False)

_NAME = "favicon.svg"


@router.get("/favicon.svg")
@router.get("/favicon.ico")
def favicon(request: Request) -> Response:
    """The icon (cached for a day); 404 while the frontend is not built."""
    path = frontend_dir(request.app.state.settings) / _NAME
    if not path.is_file():
        return Response("not found", status_code=404, media_type="text/plain")
    return FileResponse(
        path, media_type="image/svg+xml", headers={"Cache-Control": "public, max-age=86400"}
    )
