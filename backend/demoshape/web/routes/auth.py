"""Sign-in, sign-out and API tokens."""

from __future__ import annotations

from datetime import datetime
from typing import Annotated, Any

from fastapi import APIRouter, HTTPException, Request, Response
from pydantic import BaseModel, Field

from demoshape.services import accounts, tokens
from demoshape.services.login_limits import LONGEST_WAIT_S, RULES, TooManyAttempts
from demoshape.services.password_checks import BUSY_RETRY_AFTER_S, MAX_WAITING, ChecksBusy
from demoshape.services.tokens import MAX_EXPIRY_S
from demoshape.services.transactions import run_transaction
from demoshape.study.text import NoNul, PlainText
from demoshape.web.deps import ContextDep, CurrentPrincipal, SettingsDep
from demoshape.web.json_types import Whole
from demoshape.web.request_body import RequestBody
from demoshape.web.routes.ids import TokenId
from demoshape.web.routing import ApiRoute
from demoshape.web.viz_cookie import clear_viz_cookie, set_viz_cookie


class LoginIn(RequestBody):
    """Experimenter credentials."""

    # Looked up, never stored or shown: a name refused at creation simply finds no account.
    username: Annotated[str, Field(strict=True, min_length=1, max_length=80), NoNul]
    password: Annotated[str, Field(strict=True, min_length=1, max_length=200), NoNul]


class TokenIn(RequestBody):
    """A name for a new API token, and optionally its lifetime in seconds (default: that of
    the token the request is sent with; capped as ``POST /api/tokens`` says)."""

    name: Annotated[str, Field(strict=True, min_length=1, max_length=120), PlainText]
    expires_in_s: Annotated[int, Field(strict=True, ge=1, le=MAX_EXPIRY_S), Whole] | None = None


class TokenOut(BaseModel):
    """A new API token; its value is shown only now. ``expires_at`` null: it never expires."""

    id: int
    token: str
    name: str
    expires_at: datetime | None


class TokenInfoOut(BaseModel):
    """An API token as listed: never its value. ``user`` null: issued before there were users
    (it speaks for the first admin)."""

    id: int
    name: str
    user: str | None
    created_at: datetime
    expires_at: datetime | None


router = APIRouter(prefix="/api", tags=["auth"], route_class=ApiRoute)
LOGIN_PATH = "/api/auth/login"

_RULES = "; ".join(
    f"{rule.max_attempts} for one {rule.scope} in {rule.window_s:.0f} s" for rule in RULES
)


def _retry_after(longest: int, required: bool = True) -> dict[str, Any]:
    return {
        "Retry-After": {
            "description": f"Whole seconds to wait (1 to {longest}).",
            "required": required,
            "schema": {"type": "integer"},
        }
    }


# Their bodies are problem+json: the route class refers them to the Problem schema.
_LOGIN_RESPONSES: dict[int | str, dict[str, Any]] = {
    401: {
        "description": "Wrong username or password; counts towards the rate limits.",
    },
    429: {
        "description": f"Too many wrong logins in the last window of a rate limit ({_RULES}): "
        "try again after `Retry-After` seconds.",
        "headers": _retry_after(LONGEST_WAIT_S),
    },
    503: {
        "description": f"The password checks are busy ({MAX_WAITING} already waiting, or this "
        "one could not start soon enough): try again after `Retry-After` seconds; the attempt "
        "does not count. Or the database is unavailable (no `Retry-After`).",
        "headers": _retry_after(BUSY_RETRY_AFTER_S, required=False),
    },
}

_REFUSED = {
    "address and username": "for this username from this address",
    "username": "for this username",
    "address": "from this address",
}


def busy_detail(busy: ChecksBusy) -> str:
    """The 503's detail when the password checks cannot take a login."""
    return f"too many logins at once: try again in {busy.retry_after_s} s"


def busy_headers(busy: ChecksBusy) -> dict[str, str]:
    """The 503's headers when the password checks cannot take a login."""
    return {"Retry-After": str(busy.retry_after_s)}


@router.post(LOGIN_PATH.removeprefix("/api"), status_code=201, responses=_LOGIN_RESPONSES)
async def login(
    body: LoginIn, request: Request, response: Response, context: ContextDep, settings: SettingsDep
) -> TokenOut:
    """Exchange experimenter credentials for a new Bearer token, valid for
    ``DEMOSHAPE_LOGIN_TOKEN_TTL_S`` (default 12 h).

    Wrong credentials are rate-limited per client address and username, per username and per
    address (see README); the password is checked on a queue of its own, which answers 503
    when full. The answer also sets the 3D page's cookie (HttpOnly, SameSite=Strict,
    `Path=/viz`) holding the same token.
    """
    address = request.client.host if request.client is not None else ""
    ttl = settings.login_token_ttl_s
    issued = await accounts.login(context, address, body.username, body.password, ttl)
    if isinstance(issued, TooManyAttempts):
        raise HTTPException(
            429,
            f"too many wrong logins {_REFUSED[issued.scope]}: "
            f"try again in {issued.retry_after_s} s",
            {"Retry-After": str(issued.retry_after_s)},
        )
    if isinstance(issued, ChecksBusy):
        raise HTTPException(503, busy_detail(issued), busy_headers(issued))
    if issued is None:
        raise HTTPException(401, "wrong username or password", {"WWW-Authenticate": "Bearer"})
    token = TokenOut.model_validate(issued, from_attributes=True)
    set_viz_cookie(response, token.token, secure=request.url.scheme == "https")
    return token


@router.post(
    "/auth/logout",
    status_code=204,
    responses={409: {"description": "The server's DEMOSHAPE_API_TOKEN cannot be revoked."}},
)
async def logout(principal: CurrentPrincipal, context: ContextDep) -> Response:
    """Revoke the token this request is sent with (sign-out), and clear the 3D page's cookie."""
    await run_transaction(context, tokens.logout, principal)
    response = Response(status_code=204)
    clear_viz_cookie(response)
    return response


@router.post(
    "/tokens",
    status_code=201,
    responses={409: {"description": "The token the request is sent with was revoked meanwhile."}},
)
def create_token(
    body: TokenIn, principal: CurrentPrincipal, context: ContextDep, settings: SettingsDep
) -> TokenOut:
    """A new named API token for a script (shown once), for the caller's own user.

    It expires with the token this request is sent with, or after ``expires_in_s`` seconds
    if given: for an experimenter never later than their own token, for an admin at most
    ``DEMOSHAPE_MAX_TOKEN_TTL_S`` (default 90 days) from now. ``expires_at`` says when.
    """
    ttl = settings.max_token_ttl_s
    issued = tokens.mint(context, principal, body.name, body.expires_in_s, ttl)
    return TokenOut.model_validate(issued, from_attributes=True)


@router.get("/tokens")
def list_tokens(principal: CurrentPrincipal, context: ContextDep) -> list[TokenInfoOut]:
    """The API tokens: an admin sees every one, an experimenter their own (never a value)."""
    listed = tokens.listed(context, principal)
    return [TokenInfoOut.model_validate(info, from_attributes=True) for info in listed]


@router.delete(
    "/tokens/{token_id}",
    status_code=204,
    responses={404: {"description": "No such token, or (for an experimenter) not theirs."}},
)
def revoke_token(token_id: TokenId, principal: CurrentPrincipal, context: ContextDep) -> Response:
    """Revoke a token at once: an admin any, an experimenter only their own."""
    tokens.revoke(context, token_id, principal)
    return Response(status_code=204)
