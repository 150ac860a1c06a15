"""FastAPI dependencies: the app's service and settings, and authentication."""

from __future__ import annotations

import hmac
from typing import Annotated

from fastapi import Depends, Header, HTTPException, Request
from fastapi.security import HTTPAuthorizationCredentials, HTTPBearer

from demoshape.settings import Settings
from demoshape.store import accounts
from demoshape.study.service import StudyService
from demoshape.web.blocking import run_transaction

_bearer = HTTPBearer(auto_error=False, description="An API token (see README: Scripts).")


async def get_service(request: Request) -> StudyService:
    """The app's study service."""
    service: StudyService = request.app.state.service
    return service


async def get_settings(request: Request) -> Settings:
    """The app's settings."""
    settings: Settings = request.app.state.settings
    return settings


ServiceDep = Annotated[StudyService, Depends(get_service)]
SettingsDep = Annotated[Settings, Depends(get_settings)]


def _token_known(service: StudyService, token: str) -> bool:
    with service.database.reading() as session:
        return accounts.token_known(session, token)


async def require_experimenter(
    request: Request,
    credentials: Annotated[HTTPAuthorizationCredentials | None, Depends(_bearer)],
) -> None:
    """Accept ``DEMOSHAPE_API_TOKEN`` or an issued token; otherwise 401.

    Runs on the event loop: the environment's token needs no database look-up. The service
    and settings are read from the app, not as dependencies: every experimenter request
    solves this one, and each sub-dependency costs FastAPI a resolution.
    """
    service: StudyService = request.app.state.service
    settings: Settings = request.app.state.settings
    challenge = {"WWW-Authenticate": "Bearer"}
    if credentials is None or credentials.scheme.lower() != "bearer":
        raise HTTPException(401, "this route needs 'Authorization: Bearer <token>'", challenge)
    token = credentials.credentials
    if settings.api_token and hmac.compare_digest(token.encode(), settings.api_token.encode()):
        return
    if await run_transaction(service.database, _token_known, service, token):
        return
    raise HTTPException(401, "unknown token", challenge)


Experimenter = Depends(require_experimenter)

IdempotencyKey = Annotated[
    str | None,
    Header(
        alias="Idempotency-Key",
        min_length=1,
        max_length=200,
        pattern=r"^[\x21-\x7e]+$",
        description="A client-chosen key; a retry with the same key is not stored twice.",
    ),
]
