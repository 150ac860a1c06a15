"""The API's route class: authentication before the body, and the statuses a route can send.

FastAPI reads and parses a request's body before it solves the route's dependencies, so a
body sent without a token would be parsed (and could be refused with 422) before the 401.
:class:`ApiRoute` authenticates in the route's handler, before the body is read: a route
class, not an ASGI middleware, because only the matched route knows whether it needs a token
(a middleware would have to match every path a second time). The price: a router must be
built with ``route_class=ApiRoute`` (``tests/web/test_openapi_responses.py`` checks that every
route is one), and the dependency :data:`~demoshape.web.deps.Experimenter` then only marks
the route (it finds the request authenticated already and returns at once).

The same class documents the refusals a route can send, from what the route takes, by the
rules of :func:`refusals`, so a route added later gets them by the same rules; a status a
rule cannot see (say 429) is declared in the decorator's ``responses`` (its description and
headers are kept) and gets the problem schema as well, unless it names another ``model``.
"""

from __future__ import annotations

from collections.abc import Callable, Coroutine, Iterator
from typing import Any

from fastapi import Request, Response
from fastapi.dependencies.models import Dependant
from fastapi.routing import APIRoute
from starlette.exceptions import HTTPException

from demoshape.web import deps
from demoshape.web.problems import MEDIA_TYPE

PROBLEM_REF = "#/components/schemas/Problem"
_UNSAFE = {"POST", "PUT", "PATCH", "DELETE"}

_DESCRIPTIONS = {
    400: "The request could not be read",
    401: "No token, or an unknown, expired or revoked one",
    403: "The token is an experimenter's; this needs an admin's",
    404: "No such resource",
    409: "Not allowed in the current state",
    412: "The session changed since the version given in If-Match",
    413: "The request body is too large",
    415: "The request body is not JSON",
    422: "Invalid input; errors names the fields",
    503: "The study's planner or the database is unavailable",
}


def _dependants(dependant: Dependant) -> Iterator[Dependant]:
    yield dependant
    for sub in dependant.dependencies:
        yield from _dependants(sub)


def _needs_token(dependant: Dependant) -> bool:
    return any(d.call is deps.require_experimenter for d in _dependants(dependant))


def admin_only(dependant: Dependant) -> bool:
    """Whether the route needs an admin's token (:data:`~demoshape.web.deps.Admin`)."""
    return any(d.call is deps.require_admin for d in _dependants(dependant))


def refusals(dependant: Dependant, methods: set[str], body: bool) -> set[int]:
    """The error statuses a route can send, from its dependencies, parameters and body.

    A token: 401; an admin's token: 403 as well. A path parameter: 404, and 409 on a write
    (the resource's state may not allow it). Any parameter or a body: 422. A body: 400, 413,
    415. An ``If-Match`` header: 412. The service context: 503 (a planner or the database
    unavailable).
    """
    every = list(_dependants(dependant))
    statuses: set[int] = set()
    if _needs_token(dependant):
        statuses.add(401)
    if admin_only(dependant):
        statuses.add(403)
    if any(d.path_params for d in every):
        statuses.add(404)
        if methods & _UNSAFE:
            statuses.add(409)
    if any(d.path_params or d.query_params or d.header_params for d in every) or body:
        statuses.add(422)
    if body:
        statuses |= {400, 413, 415}
    if any(p.alias == "If-Match" for d in every for p in d.header_params):
        statuses.add(412)
    if any(d.call is deps.get_context for d in every):
        statuses.add(503)
    return statuses


def problem_response(status: int) -> dict[str, Any]:
    """An OpenAPI response of ``status`` with the problem schema."""
    return {
        "description": _DESCRIPTIONS.get(status, "Refused"),
        "content": {MEDIA_TYPE: {"schema": {"$ref": PROBLEM_REF}}},
    }


def _json(request: Request) -> bool:
    media = request.headers.get("content-type", "").split(";")[0].strip().lower()
    return media == "application/json" or (media.startswith("application/") and "+json" in media)


def _has_body(request: Request) -> bool:
    length = request.headers.get("content-length")
    return "transfer-encoding" in request.headers or (length is not None and length != "0")


class ApiRoute(APIRoute):
    """An API route: authenticated before its body is read, its refusals documented."""

    def __init__(self, path: str, endpoint: Callable[..., Any], **kwargs: Any) -> None:
        super().__init__(path, endpoint, **kwargs)
        for status, response in self.responses.items():
            if int(status) >= 400 and "model" not in response:
                self.responses[status] = (
                    problem_response(int(status))
                    | response
                    | {"content": problem_response(int(status))["content"]}
                )
        for status in refusals(self.dependant, self.methods or set(), self.body_field is not None):
            self.responses.setdefault(status, problem_response(status))

    def get_route_handler(self) -> Callable[[Request], Coroutine[Any, Any, Response]]:
        """FastAPI's handler, after the token and the body's media type are checked."""
        handler = super().get_route_handler()
        needs_token, takes_body = _needs_token(self.dependant), self.body_field is not None

        async def checked(request: Request) -> Response:
            if needs_token:
                await deps.authenticate(request)
            if takes_body and _has_body(request) and not _json(request):
                raise HTTPException(415, "the request body must be application/json")
            return await handler(request)

        return checked
