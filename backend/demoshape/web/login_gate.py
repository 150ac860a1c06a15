"""Logins answered 503 before routing while the password checks' queue is full.

During a flood nearly every login finds the queue full (:mod:`demoshape.services.password_checks`),
and the event loop that also serves the stations spends on each one what any request costs:
routing, the body's validation, the dependencies, the exception handlers. This pure ASGI
middleware, inside the request log (so each refusal keeps its line and request id), answers
those logins with the route's own 503 before any of that, and passes every other request on
untouched. The price: while the queue is full, a login with an invalid body is answered 503
(try again) rather than 422; when a place is free the route decides as usual.
"""

from __future__ import annotations

from starlette.types import ASGIApp, Receive, Scope, Send

from demoshape.services.context import ServiceContext
from demoshape.services.password_checks import ChecksBusy
from demoshape.web.problems import send_problem
from demoshape.web.routes.auth import LOGIN_PATH, busy_detail, busy_headers


class LoginGate:
    """ASGI middleware answering a login 503 at once while ``context``'s checks are full."""

    def __init__(self, app: ASGIApp, context: ServiceContext) -> None:
        self.app = app
        self.context = context

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        """Refuse a login the password checks cannot take; pass anything else on."""
        if (
            scope["type"] == "http"
            and scope["path"] == LOGIN_PATH
            and scope["method"] == "POST"
            and self.context.password_checks.full
        ):
            busy = ChecksBusy()
            await send_problem(scope, send, 503, busy_detail(busy), busy_headers(busy))
            return
        await self.app(scope, receive, send)
