"""Request bodies are capped: 413 above :data:`MAX_BODY_BYTES`, decided before the body is read.

A pure ASGI middleware between the request log and the app: a ``Content-Length`` above the
cap is refused before routing (so before any look-up, and before authentication), and a body
without one (chunked) is counted as it streams in, the request refused the moment it passes
the cap. Every route shares the one cap: no route takes more than a protocol, which is well
under it; a route that needed more would get its own cap here, by path.
"""

from __future__ import annotations

from starlette.exceptions import HTTPException
from starlette.types import ASGIApp, Message, Receive, Scope, Send

from demoshape.web.problems import send_problem

MAX_BODY_BYTES = 1 << 20
"""The largest request body accepted (1 MiB)."""

_TOO_LARGE = f"the request body is larger than {MAX_BODY_BYTES} bytes"


def _declared_length(scope: Scope) -> int | None:
    for name, value in scope["headers"]:
        if name == b"content-length":
            return int(value) if value.isdigit() else None
    return None


class BodyLimit:
    """ASGI middleware refusing bodies above :data:`MAX_BODY_BYTES` with 413."""

    def __init__(self, app: ASGIApp) -> None:
        self.app = app

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        """Refuse a declared length above the cap, else count the body as it arrives."""
        if scope["type"] != "http":
            await self.app(scope, receive, send)
            return
        length = _declared_length(scope)
        if length is not None and length > MAX_BODY_BYTES:
            await send_problem(scope, send, 413, _TOO_LARGE)
            return
        received = 0

        async def counted() -> Message:
            nonlocal received
            message = await receive()
            if message["type"] == "http.request":
                received += len(message.get("body", b""))
                if received > MAX_BODY_BYTES:
                    # Raised inside the route's body read: FastAPI passes it on as it is.
                    raise HTTPException(413, _TOO_LARGE)
            return message

        await self.app(scope, counted, send)
