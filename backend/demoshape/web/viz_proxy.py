"""The 3D page under ``/viz/``: viser's files and WebSocket, proxied to the page's process.

The design and its trade-offs: ``docs/design/web-viz_proxy.md``.
"""

from __future__ import annotations

import asyncio
import contextlib
from typing import Any

import httpx
import websockets
from fastapi import APIRouter, FastAPI, HTTPException, Request, WebSocket
from fastapi.responses import HTMLResponse, RedirectResponse, Response
from starlette.requests import HTTPConnection
from starlette.websockets import WebSocketDisconnect, WebSocketState
from websockets.asyncio.client import ClientConnection

from demoshape.viz.process import VizAddress
from demoshape.viz.wire import FOLLOW_PARAM, FOLLOW_PATH, SECRET_HEADER
from demoshape.web.deps import token_accepted
from demoshape.web.viz_cookie import VIZ_COOKIE

VIZ_POLICY = (
    "default-src 'self'; script-src 'self' 'unsafe-inline' 'unsafe-eval' 'wasm-unsafe-eval'; "
    "style-src 'self' 'unsafe-inline'; img-src 'self' data: blob:; font-src 'self' data:; "
    "worker-src 'self' blob:; connect-src 'self' data: blob:; base-uri 'none'; "
    "object-src 'none'; form-action 'self'; frame-ancestors 'none'"
)
"""The policy of the page's files: what viser's self-unpacking client needs, nothing more."""

_VIZ_OFF = """<!doctype html>
<html lang="en"><head><meta charset="utf-8"><title>3D view off</title></head>
<body>
<h1>The 3D view is off</h1>
<p>Start the server with <code>DEMOSHAPE_VIZ_PORT</code> not 0 (e.g. 1) to get it.</p>
<p><a href="/">Back to the dashboard</a></p>
</body></html>
"""
_MAX_FRAME = 64 * 1024 * 1024
"""viser accepts frames of up to 50 MiB (renders); the proxy passes what viser accepts."""
_REFUSED = 1008  # policy violation: before accept(), the browser sees a 403 handshake
_UNAVAILABLE = 1011
RECHECK_S = 5.0
"""The most seconds an open WebSocket goes without re-checking its credential."""
_PASSED_ON = frozenset((1000, 1001, 1002, 1003, 1007, 1008, 1009, 1010, 1011))
"""viser's close codes the browser is told as they are; any other (1006: gone) is 1000."""

router = APIRouter(include_in_schema=False)


def start(app: FastAPI, viz: VizAddress | None) -> None:
    """Proxy ``/viz/`` to ``viz`` (None: the page is off)."""
    app.state.viz = viz
    app.state.viz_client = None
    if viz is not None:
        app.state.viz_client = httpx.AsyncClient(base_url=viz.url, timeout=30.0)


async def stop(app: FastAPI) -> None:
    """Close the proxy's connections to the page's process."""
    client: httpx.AsyncClient | None = app.state.viz_client
    if client is not None:
        await client.aclose()


def _bearer(connection: HTTPConnection) -> str:
    """The ``Authorization: Bearer`` token, or ``""``."""
    scheme, _, value = connection.headers.get("authorization", "").partition(" ")
    return value.strip() if scheme.lower() == "bearer" else ""


def _credential(connection: HTTPConnection) -> str:
    """The request's token: the bearer header first, then the cookie (``""``: none)."""
    return _bearer(connection) or connection.cookies.get(VIZ_COOKIE, "")


async def _accepted(connection: HTTPConnection, token: str) -> bool:
    """Whether ``token`` admits an experimenter now."""
    if not token or len(token) > 512:
        return False
    app = connection.app
    return await token_accepted(app.state.context, app.state.settings, token)


async def _admitted(connection: HTTPConnection) -> bool:
    """Whether the request carries an experimenter's token (header first, then cookie)."""
    return await _accepted(connection, _credential(connection))


def _own_origin(connection: HTTPConnection) -> str:
    scheme = "https" if connection.url.scheme in ("https", "wss") else "http"
    return f"{scheme}://{connection.headers.get('host', '')}"


def _from_this_origin(request: Request) -> bool:
    """Whether a write comes from this server's pages or a script: this ``Origin``, or none
    and an ``Authorization`` header (a cookie alone could be any same-site page's)."""
    origin = request.headers.get("origin")
    if origin is not None:
        return origin == _own_origin(request)
    return bool(_bearer(request))


@router.get("/viz")
def viz_without_slash() -> Response:
    """The 3D page lives under ``/viz/``."""
    return RedirectResponse("/viz/", status_code=308)


def _refused() -> HTTPException:
    return HTTPException(
        401, "the 3D page needs an experimenter's token", {"WWW-Authenticate": "Bearer"}
    )


async def _upstream(request: Request, viz: VizAddress, path: str, params: Any) -> httpx.Response:
    """The page's process's answer to ``GET path?params`` (503 when it does not answer)."""
    client: httpx.AsyncClient = request.app.state.viz_client
    try:
        return await client.get(
            path, params=params, headers={SECRET_HEADER: viz.secret, "Accept-Encoding": "identity"}
        )
    except httpx.TransportError as error:
        raise HTTPException(503, "the 3D page's process does not answer") from error


@router.post("/viz/follow", status_code=204)
async def viz_follow(request: Request, participant: int) -> Response:
    """Make the 3D page follow ``participant`` (404: unknown; 503: the page is off; 403:
    neither this server's ``Origin`` nor an ``Authorization`` header)."""
    viz: VizAddress | None = request.app.state.viz
    if viz is None:
        raise HTTPException(503, "the 3D view is off")
    if not await _admitted(request):
        raise _refused()
    if not _from_this_origin(request):
        raise HTTPException(403, "the 3D page follows only this server's own pages")
    upstream = await _upstream(request, viz, FOLLOW_PATH, {FOLLOW_PARAM: participant})
    if upstream.status_code == 404:
        raise HTTPException(404, f"no participant {participant}")
    if upstream.status_code != 204:
        raise HTTPException(503, "the 3D page's process did not follow")
    return Response(status_code=204, headers={"Cache-Control": "no-store"})


@router.get("/viz/{path:path}")
async def viz_files(request: Request, path: str) -> Response:
    """viser's client files, for a signed-in experimenter (503 when the page is off)."""
    viz: VizAddress | None = request.app.state.viz
    if viz is None:
        return HTMLResponse(_VIZ_OFF, status_code=503, headers={"Cache-Control": "no-store"})
    if not await _admitted(request):
        if "text/html" in request.headers.get("accept", ""):
            return RedirectResponse("/", status_code=303, headers={"Cache-Control": "no-store"})
        raise _refused()
    if f"/{path}" == FOLLOW_PATH:
        raise HTTPException(404, "not a file of the 3D page")
    upstream = await _upstream(request, viz, f"/{path}", request.query_params)
    headers = {"Content-Security-Policy": VIZ_POLICY, "Cache-Control": "no-store"}
    media_type = upstream.headers.get("content-type", "application/octet-stream")
    return Response(upstream.content, upstream.status_code, headers, media_type)


@router.websocket("/viz")  # where viser's client connects, from /viz/
@router.websocket("/viz/{path:path}")
async def viz_socket(websocket: WebSocket, path: str = "") -> None:
    """viser's WebSocket, for a signed-in experimenter's page of this origin."""
    viz: VizAddress | None = websocket.app.state.viz
    origin = websocket.headers.get("origin")
    if viz is None or (origin is not None and origin != _own_origin(websocket)):
        await websocket.close(_REFUSED)
        return
    token = _credential(websocket)
    if not await _accepted(websocket, token):
        await websocket.close(_REFUSED)
        return
    try:
        upstream = await websockets.connect(
            viz.url.replace("http://", "ws://", 1) + f"/{path}",
            additional_headers={SECRET_HEADER: viz.secret},
            subprotocols=websocket.scope.get("subprotocols") or None,
            max_size=_MAX_FRAME,
            compression=None,
            open_timeout=30.0,
        )
    except (OSError, TimeoutError, websockets.InvalidHandshake):
        await websocket.close(_UNAVAILABLE)
        return
    async with upstream:
        await websocket.accept(subprotocol=upstream.subprotocol)
        await _relay(websocket, upstream, token)


async def _relay(websocket: WebSocket, upstream: ClientConnection, token: str) -> None:
    """Pass frames both ways until either side closes or ``token`` stops admitting, then
    close the other side (1008 to the browser when the token ended)."""
    watch = asyncio.create_task(_until_refused(websocket, token))
    tasks = [
        asyncio.create_task(_browser_to_viser(websocket, upstream)),
        asyncio.create_task(_viser_to_browser(websocket, upstream)),
        watch,
    ]
    try:
        await asyncio.wait(tasks, return_when=asyncio.FIRST_COMPLETED)
    finally:
        ended = watch.done() and not watch.cancelled() and watch.exception() is None
        for task in tasks:
            task.cancel()
        await asyncio.gather(*tasks, return_exceptions=True)
        open_ = (websocket.application_state, websocket.client_state)
        if open_ == (WebSocketState.CONNECTED, WebSocketState.CONNECTED):
            with contextlib.suppress(RuntimeError, OSError, WebSocketDisconnect):
                code = _REFUSED if ended else upstream.close_code
                await websocket.close(code if code in _PASSED_ON else 1000)


async def _until_refused(websocket: WebSocket, token: str) -> None:
    """Return once ``token`` no longer admits: re-checked every :data:`RECHECK_S` seconds
    and at each revocation in this process."""
    revocations = websocket.app.state.context.revocations
    with revocations.subscription() as revoked:
        while await _accepted(websocket, token):
            with contextlib.suppress(TimeoutError):
                await asyncio.wait_for(revoked.wait(), RECHECK_S)
            revoked.clear()


async def _browser_to_viser(websocket: WebSocket, upstream: ClientConnection) -> None:
    while True:
        message = await websocket.receive()
        if message["type"] == "websocket.disconnect":
            return
        data = message.get("bytes")
        await upstream.send(data if data is not None else message.get("text", ""))


async def _viser_to_browser(websocket: WebSocket, upstream: ClientConnection) -> None:
    with contextlib.suppress(websockets.ConnectionClosed):
        async for data in upstream:
            if isinstance(data, bytes):
                await websocket.send_bytes(data)
            else:
                await websocket.send_text(data)


def install(app: FastAPI) -> None:
    """Serve ``/viz`` and ``/viz/`` (before the pages)."""
    app.include_router(router)
