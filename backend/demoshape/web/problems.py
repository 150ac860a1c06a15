"""Errors as RFC 9457 ``application/problem+json`` responses, and their schema.

The handlers below answer what the routes raise. What happens outside a route (a body over
the cap, an unexpected exception) is answered by the ASGI middlewares with
:func:`send_problem`, so that every refusal has the same shape. A problem's ``type`` is
``about:blank`` (the status says what happened) unless a refusal needs telling apart from the
others of its status: then it has a type URI of its own, below, for a client to act on.
"""

from __future__ import annotations

import json
from collections.abc import Mapping
from typing import Any

from fastapi import FastAPI, Request
from fastapi.exceptions import RequestValidationError
from fastapi.responses import JSONResponse
from pydantic import BaseModel, Field
from starlette.exceptions import HTTPException
from starlette.types import Scope, Send

from demoshape.study.errors import (
    InvalidInputError,
    NotFoundError,
    PlannerNotReadyError,
    PlannerUnavailableError,
    PredecessorNotStoredError,
    StaleVersionError,
    StateConflictError,
    StationUnreachableError,
)

MEDIA_TYPE = "application/problem+json"
BLANK = "about:blank"
PROBLEM_TYPE_PREFIX = "tag:demoshape,2026:problem/"
PREDECESSOR_NOT_STORED = PROBLEM_TYPE_PREFIX + "queue-predecessor-not-stored"
PLANNER_SOLVING = PROBLEM_TYPE_PREFIX + "planner-solving"
PLANNER_FAILED = PROBLEM_TYPE_PREFIX + "planner-failed"
PROBLEM_TYPES = {
    PREDECESSOR_NOT_STORED: "409: a throw from a station's queue whose predecessor in it "
    "(Queue-Predecessor) was not stored: an earlier entry was refused, so this one is refused "
    "too.",
    PLANNER_SOLVING: "409: the active block waits for its exact policy, being solved off the "
    "request path; ask again after Retry-After seconds.",
    PLANNER_FAILED: "409: the active block's exact policy could not be solved (detail says "
    "why; a restart of the server tries again).",
}

_TITLES = {
    400: "Bad request",
    401: "Not authenticated",
    403: "Forbidden",
    404: "Not found",
    405: "Method not allowed",
    409: "Conflict with the session's state",
    412: "The session changed meanwhile",
    413: "Request body too large",
    415: "Unsupported media type",
    422: "Invalid input",
    429: "Too many requests",
    500: "Internal server error",
    503: "Service unavailable",
}


class FieldError(BaseModel):
    """One offending input: where it is, what is wrong, and a machine-readable kind."""

    field: str = Field(description="The field, dotted (e.g. protocol.feature.interval).")
    message: str
    type: str | None


class Problem(BaseModel):
    """An RFC 9457 problem; ``errors`` lists the offending fields of a 412 or 422."""

    type: str = Field(
        description="about:blank (the status says what happened) unless one of these names "
        "the refusal: " + "; ".join(f"`{t}`: {d}" for t, d in PROBLEM_TYPES.items())
    )
    title: str
    status: int
    detail: str
    instance: str = Field(description="The request's path.")
    errors: list[FieldError] | None = None


def _body(status: int, detail: str, instance: str, type_: str = BLANK) -> dict[str, Any]:
    return {
        "type": type_,
        "title": _TITLES.get(status, "Error"),
        "status": status,
        "detail": detail,
        "instance": instance,
    }


async def send_problem(
    scope: Scope, send: Send, status: int, detail: str, extra: Mapping[str, str] | None = None
) -> None:
    """Answer the ASGI request ``scope`` with a problem (for middlewares, outside a route),
    with the ``extra`` headers if any."""
    content = json.dumps(_body(status, detail, scope["path"])).encode()
    headers = [(b"content-type", MEDIA_TYPE.encode()), (b"content-length", b"%d" % len(content))]
    headers += [(name.lower().encode(), value.encode()) for name, value in (extra or {}).items()]
    await send({"type": "http.response.start", "status": status, "headers": headers})
    await send({"type": "http.response.body", "body": content})


def problem(
    status: int,
    detail: str,
    request: Request,
    errors: list[dict[str, Any]] | None = None,
    headers: Mapping[str, str] | None = None,
    type_: str = BLANK,
) -> JSONResponse:
    """A problem response with ``status``, a title, ``detail``, optional field errors and
    its problem type (``about:blank`` unless given)."""
    body = _body(status, detail, request.url.path, type_)
    if errors is not None:
        body["errors"] = errors
    return JSONResponse(
        body, status_code=status, media_type=MEDIA_TYPE, headers=dict(headers or {})
    )


def _field(loc: tuple[Any, ...] | list[Any]) -> str:
    parts = [str(p) for p in loc]
    if parts and parts[0] in ("body", "query", "path", "header"):
        parts = parts[1:] if parts[0] == "body" else parts
    return ".".join(parts) or "body"


def install(app: FastAPI) -> None:
    """Register the problem handlers on ``app``."""

    @app.exception_handler(RequestValidationError)
    async def _validation(request: Request, exc: RequestValidationError) -> JSONResponse:
        errors = [
            {"field": _field(e.get("loc", ())), "message": str(e.get("msg")), "type": e.get("type")}
            for e in exc.errors()
        ]
        return problem(422, "the request has invalid fields", request, errors)

    @app.exception_handler(InvalidInputError)
    async def _invalid(request: Request, exc: InvalidInputError) -> JSONResponse:
        errors = [{"field": exc.field, "message": exc.message, "type": "value_error"}]
        return problem(422, exc.message, request, errors)

    @app.exception_handler(NotFoundError)
    async def _not_found(request: Request, exc: NotFoundError) -> JSONResponse:
        return problem(404, str(exc), request)

    @app.exception_handler(StateConflictError)
    async def _conflict(request: Request, exc: StateConflictError) -> JSONResponse:
        return problem(409, str(exc), request)

    @app.exception_handler(PredecessorNotStoredError)
    async def _predecessor(request: Request, exc: PredecessorNotStoredError) -> JSONResponse:
        return problem(409, str(exc), request, type_=PREDECESSOR_NOT_STORED)

    @app.exception_handler(StaleVersionError)
    async def _stale(request: Request, exc: StaleVersionError) -> JSONResponse:
        errors = [{"field": "If-Match", "message": str(exc), "type": "stale_version"}]
        headers = {"ETag": f'"{exc.current}"'}
        return problem(412, str(exc), request, errors, headers)

    @app.exception_handler(PlannerNotReadyError)
    async def _waiting(request: Request, exc: PlannerNotReadyError) -> JSONResponse:
        retry = exc.status.retry_after_s
        headers = None if retry is None else {"Retry-After": str(retry)}
        kind = PLANNER_SOLVING if exc.status.state == "solving" else PLANNER_FAILED
        return problem(409, str(exc), request, headers=headers, type_=kind)

    @app.exception_handler(PlannerUnavailableError)
    async def _planner(request: Request, exc: PlannerUnavailableError) -> JSONResponse:
        return problem(503, str(exc), request)

    @app.exception_handler(StationUnreachableError)
    async def _station(request: Request, exc: StationUnreachableError) -> JSONResponse:
        return problem(503, str(exc), request)

    @app.exception_handler(HTTPException)
    async def _http(request: Request, exc: HTTPException) -> JSONResponse:
        return problem(exc.status_code, str(exc.detail), request, headers=exc.headers)
