"""Sign-in and API tokens."""

from __future__ import annotations

from fastapi import APIRouter, HTTPException

from demoshape.services import accounts
from demoshape.web.deps import ContextDep, Experimenter
from demoshape.web.routing import ApiRoute
from demoshape.web.schemas import LoginIn, TokenIn, TokenOut

router = APIRouter(prefix="/api", tags=["auth"], route_class=ApiRoute)


@router.post(
    "/auth/login",
    status_code=201,
    responses={401: {"description": "Wrong username or password"}},
)
def login(body: LoginIn, context: ContextDep) -> TokenOut:
    """Exchange experimenter credentials for a new Bearer token."""
    issued = accounts.login(context, body.username, body.password)
    if issued is None:
        raise HTTPException(401, "wrong username or password", {"WWW-Authenticate": "Bearer"})
    return TokenOut.model_validate(issued, from_attributes=True)


@router.post("/tokens", status_code=201, dependencies=[Experimenter])
def create_token(body: TokenIn, context: ContextDep) -> TokenOut:
    """A new named API token for a script (shown once)."""
    return TokenOut.model_validate(accounts.issue_token(context, body.name), from_attributes=True)
