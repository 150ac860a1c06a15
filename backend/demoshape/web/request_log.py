"""One JSON line per HTTP request on the ``demoshape.requests`` logger (stderr by default).

A line holds the time, a request id (also sent back as ``X-Request-ID``), the method, the
route's template, the status and the duration. Never the path itself, the query string, a
header or a body: no participant code, questionnaire token or credential reaches the log.

A pure ASGI middleware, without BaseHTTPMiddleware's task and streams per request: what it
costs (tens of microseconds, on the event loop) is mostly the log record and its JSON.

It is also where an unexpected exception ends: logged on ``demoshape.web`` with the route's
template, the request id, the exception's type and its frames, and answered with a 500
problem carrying the request id, instead of reaching the server, which would close the
keep-alive connection and send a bare 500. The exception's message is not logged: it may
quote the request (a questionnaire token in a path, a SQL statement's parameters). The price
is that the message has to be found again from the frames.
"""

from __future__ import annotations

import json
import logging
import os
import sys
import time
import traceback
from datetime import UTC, datetime
from typing import Any

from fastapi import FastAPI
from starlette.types import ASGIApp, Message, Receive, Scope, Send

from demoshape.web.problems import send_problem

LOGGER = logging.getLogger("demoshape.requests")
_errors = logging.getLogger("demoshape.web")


class JsonFormatter(logging.Formatter):
    """A record as one JSON object: its time, then its ``fields`` (or level and message)."""

    def format(self, record: logging.LogRecord) -> str:
        """The record's JSON line."""
        fields = getattr(record, "fields", None) or {
            "level": record.levelname.lower(),
            "message": record.getMessage(),
        }
        stamp = datetime.fromtimestamp(record.created, UTC).isoformat(timespec="milliseconds")
        return json.dumps({"time": stamp, **fields}, separators=(",", ":"))


class StderrHandler(logging.Handler):
    """Writes each record to ``sys.stderr`` as it is at the time (tests replace it)."""

    def emit(self, record: logging.LogRecord) -> None:
        """Write the formatted record and a newline."""
        try:
            sys.stderr.write(self.format(record) + "\n")
            sys.stderr.flush()
        except Exception:
            self.handleError(record)


class RequestLog:
    """ASGI middleware logging each HTTP request when its response is done."""

    def __init__(self, app: ASGIApp) -> None:
        self.app = app

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        """Pass the request on, tagging the response with the request id, then log it."""
        if scope["type"] != "http":
            await self.app(scope, receive, send)
            return
        request_id = os.urandom(8).hex()
        header = (b"x-request-id", request_id.encode())
        status = 0  # until a response starts
        start = time.perf_counter()

        async def send_tagged(message: Message) -> None:
            nonlocal status
            if message["type"] == "http.response.start":
                status = message["status"]
                message = {**message, "headers": [*message.get("headers", ()), header]}
            await send(message)

        try:
            await self.app(scope, receive, send_tagged)
        except Exception as exc:
            route = getattr(scope.get("route"), "path", None)
            where = f"{scope['method']} {route} (request {request_id})"
            _errors.error("unhandled %s on %s\n%s", _types(exc), where, _frames(exc))
            if status:
                raise
            await send_problem(scope, send_tagged, 500, "an unexpected error; nothing was stored")
        finally:
            fields: dict[str, Any] = {
                "request_id": request_id,
                "method": scope["method"],
                # The router sets "route" on a match; an unmatched path is not logged at all.
                "route": getattr(scope.get("route"), "path", None),
                "status": status,
                "duration_ms": round((time.perf_counter() - start) * 1000, 3),
            }
            LOGGER.info("request", extra={"fields": fields})


def _types(exc: BaseException) -> str:
    """The exception's type and those of its causes, outermost first."""
    names: list[str] = []
    seen: BaseException | None = exc
    while seen is not None and len(names) < 10:
        names.append(type(seen).__name__)
        seen = seen.__cause__ or seen.__context__
    return " from ".join(names)


def _frames(exc: BaseException) -> str:
    """Where the exception was raised: its traceback's frames, without its message."""
    return "".join(traceback.format_tb(exc.__traceback__)).rstrip()


def install(app: FastAPI) -> None:
    """Log ``app``'s requests; the logger gets the JSON stderr handler unless it has one."""
    if not LOGGER.handlers:
        handler = StderrHandler()
        handler.setFormatter(JsonFormatter())
        LOGGER.addHandler(handler)
        LOGGER.setLevel(logging.INFO)
        LOGGER.propagate = False
    app.add_middleware(RequestLog)
