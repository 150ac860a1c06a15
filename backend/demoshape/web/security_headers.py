"""Security headers on every HTTP response, the problems included.

Every response carries :data:`CONTENT_SECURITY_POLICY` (scripts, styles, images, fonts and
connections from this origin only, no inline script, never framed), ``X-Content-Type-Options:
nosniff`` and ``Referrer-Policy: no-referrer``; ``/api/*`` answers ``Cache-Control: no-store``;
over TLS (the ASGI scheme is ``https``) ``Strict-Transport-Security: max-age=31536000`` too.

A route may send its own ``Content-Security-Policy`` (``/docs`` does, for Swagger UI's data:
images): the middleware adds only the headers a response lacks, except ``Cache-Control`` on
the API, which it always replaces.

A pure ASGI middleware, outermost, so the request log's 500, the body limit's 413 and the
router's 404 get the headers as well. The price: a few hundred bytes a response, and a page
can never run an inline script or load anything from a CDN; a new page that needs either
must ship its script as a file (or declare a hash in its own policy). With HSTS a browser
that once saw the server over TLS refuses plain HTTP to that host for a year.
"""

from __future__ import annotations

from starlette.types import ASGIApp, Message, Receive, Scope, Send

CONTENT_SECURITY_POLICY = (
    "default-src 'self'; base-uri 'none'; object-src 'none'; form-action 'self'; "
    "frame-ancestors 'none'"
)
"""The policy of every page and response that does not declare its own."""

HSTS = b"max-age=31536000"
"""``Strict-Transport-Security`` over TLS: a year, this host only."""

_COMMON = (
    (b"content-security-policy", CONTENT_SECURITY_POLICY.encode()),
    (b"x-content-type-options", b"nosniff"),
    (b"referrer-policy", b"no-referrer"),
)


def _headers(scope: Scope, headers: list[tuple[bytes, bytes]]) -> list[tuple[bytes, bytes]]:
    """``headers`` with the security headers the response lacks added."""
    api = scope["path"] == "/api" or scope["path"].startswith("/api/")
    if api:
        headers = [(name, value) for name, value in headers if name.lower() != b"cache-control"]
        headers.append((b"cache-control", b"no-store"))
    present = {name.lower() for name, _ in headers}
    added = [(name, value) for name, value in _COMMON if name not in present]
    if scope.get("scheme") == "https" and b"strict-transport-security" not in present:
        added.append((b"strict-transport-security", HSTS))
    return [*headers, *added]


class SecurityHeaders:
    """ASGI middleware adding the security headers to each HTTP response."""

    def __init__(self, app: ASGIApp) -> None:
        self.app = app

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        """Pass the request on, adding the headers as the response starts."""
        if scope["type"] != "http":
            await self.app(scope, receive, send)
            return

        async def send_secured(message: Message) -> None:
            if message["type"] == "http.response.start":
                headers = _headers(scope, list(message.get("headers", ())))
                message = {**message, "headers": headers}
            await send(message)

        await self.app(scope, receive, send_secured)
