"""The 3D page's viser answers only the study server's proxy, and never opens a tunnel.

The design and its trade-offs: ``docs/design/viz-gate.md``.
"""

from __future__ import annotations

import hmac
import threading
from collections.abc import Callable
from http import HTTPStatus
from typing import Any

import viser
import websockets.asyncio.server as ws_server
from websockets.asyncio.server import ServerConnection
from websockets.http11 import Request, Response

from demoshape.viz.wire import SECRET_HEADER

Intercept = Callable[[ServerConnection, Request], Response | None]
"""Looks at an admitted request first: a response answers it, None passes it on to viser."""

_starting = threading.Lock()


class NoShareViser(viser.ViserServer):
    """A viser server that never opens a share tunnel."""

    def request_share_url(self, verbose: bool = True) -> None:
        """Refuse (no URL, no tunnel): the 3D page is never shared outside the study server."""


def _gate(secret: str, inner: Any, intercept: Intercept | None) -> Any:
    """``intercept``, then ``inner`` (viser's ``process_request``), for requests with ``secret``."""
    expected = secret.encode()

    def process_request(connection: ServerConnection, request: Request) -> Response | None:
        sent = request.headers.get(SECRET_HEADER, "").encode()
        if not hmac.compare_digest(sent, expected):
            return connection.respond(HTTPStatus.FORBIDDEN, "Forbidden\n")
        answered = None if intercept is None else intercept(connection, request)
        if answered is not None:
            return answered
        return None if inner is None else inner(connection, request)

    return process_request


def gated_viser(
    secret: str, host: str, port: int, intercept: Intercept | None = None
) -> viser.ViserServer:
    """A started viser on ``host``:``port`` that refuses requests without ``secret``.

    Admitted requests go to ``intercept`` first (see :data:`Intercept`).
    """
    if not secret:
        raise ValueError("the 3D page needs a secret")
    original = ws_server.serve
    installed = threading.Event()

    class GatedServe(original):  # type: ignore[valid-type, misc]
        def __init__(self, *args: Any, process_request: Any = None, **kwargs: Any) -> None:
            super().__init__(
                *args, process_request=_gate(secret, process_request, intercept), **kwargs
            )
            installed.set()

    with _starting:
        ws_server.serve = GatedServe  # type: ignore[misc]
        try:
            server = NoShareViser(host=host, port=port, label="demoshape", verbose=False)
        finally:
            ws_server.serve = original  # type: ignore[misc]
    if not installed.is_set():
        server.stop()
        raise RuntimeError("viser did not start through the secret's gate: refusing to serve")
    server.gui.configure_theme(show_share_button=False)
    return server
