"""Sign-in and API tokens."""

from __future__ import annotations

from typing import Any

from fastapi import APIRouter, HTTPException, Request, Response

from demoshape.services import accounts
from demoshape.services.login_limits import MAX_FAILURES, WINDOW_S, TooManyAttempts
from demoshape.web.deps import ContextDep, Experimenter
from demoshape.web.routing import ApiRoute
from demoshape.web.schemas import LoginIn, TokenIn, TokenOut
from demoshape.web.viz_cookie import set_viz_cookie

router = APIRouter(prefix="/api", tags=["auth"], route_class=ApiRoute)

# Their bodies are problem+json: the route class refers them to the Problem schema.
_LOGIN_RESPONSES: dict[int | str, dict[str, Any]] = {
    401: {
        "description": "Wrong username or password; counts towards the rate limit.",
    },
    429: {
        "description": f"{MAX_FAILURES} wrong logins for this username from this address in "
        f"the last {WINDOW_S:.0f} s: try again after `Retry-After` seconds.",
        "headers": {
            "Retry-After": {
                "description": f"Whole seconds to wait (1 to {WINDOW_S:.0f}).",
                "required": True,
                "schema": {"type": "integer"},
            }
        },
    },
}


@router.post("/auth/login", status_code=201, responses=_LOGIN_RESPONSES)
def login(body: LoginIn, request: Request, response: Response, context: ContextDep) -> TokenOut:
    """Exchange experimenter credentials for a new Bearer token.

    Wrong credentials are rate-limited per client address and username (see README). The
    answer also sets the 3D page's cookie (HttpOnly, SameSite=Strict, `Path=/viz`) holding
    the same token.
    """
    address = request.client.host if request.client is not None else ""
    issued = accounts.login(context, address, body.username, body.password)
    if isinstance(issued, TooManyAttempts):
        raise HTTPException(
            429,
            f"too many wrong logins for this username: try again in {issued.retry_after_s} s",
            {"Retry-After": str(issued.retry_after_s)},
        )
    if issued is None:
        raise HTTPException(401, "wrong username or password", {"WWW-Authenticate": "Bearer"})
    token = TokenOut.model_validate(issued, from_attributes=True)
    set_viz_cookie(response, token.token, secure=request.url.scheme == "https")
    return token


@router.post("/tokens", status_code=201, dependencies=[Experimenter])
def create_token(body: TokenIn, context: ContextDep) -> TokenOut:
    """A new named API token for a script (shown once)."""
    return TokenOut.model_validate(accounts.issue_token(context, body.name), from_attributes=True)
