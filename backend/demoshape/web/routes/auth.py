"""Sign-in and API tokens."""

from __future__ import annotations

from fastapi import APIRouter, HTTPException

from demoshape.store import accounts
from demoshape.web.deps import Experimenter, ServiceDep
from demoshape.web.schemas import LoginIn, TokenIn, TokenOut

router = APIRouter(prefix="/api", tags=["auth"])


@router.post("/auth/login", status_code=201)
def login(body: LoginIn, service: ServiceDep) -> TokenOut:
    """Exchange experimenter credentials for a new Bearer token."""
    with service.database.writing() as session:
        user = accounts.login(session, body.username, body.password)
        if user is None:
            raise HTTPException(401, "wrong username or password", {"WWW-Authenticate": "Bearer"})
        name = f"login {user.username}"
        return TokenOut(token=accounts.issue_token(session, name, user), name=name)


@router.post("/tokens", status_code=201, dependencies=[Experimenter])
def create_token(body: TokenIn, service: ServiceDep) -> TokenOut:
    """A new named API token for a script (shown once)."""
    with service.database.writing() as session:
        return TokenOut(token=accounts.issue_token(session, body.name), name=body.name)
