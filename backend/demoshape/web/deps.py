"""FastAPI dependencies: the app's service context and settings, and authentication."""

from __future__ import annotations

import hmac
from typing import Annotated

from fastapi import Depends, Header, HTTPException, Request
from fastapi.security import HTTPAuthorizationCredentials, HTTPBearer

from demoshape.services import accounts, erasure
from demoshape.services.accounts import Principal
from demoshape.services.context import ServiceContext
from demoshape.services.transactions import run_transaction
from demoshape.settings import Settings

_bearer = HTTPBearer(auto_error=False, description="An API token (see README: Scripts).")


async def get_context(request: Request) -> ServiceContext:
    """The app's service context: what every use case works with."""
    context: ServiceContext = request.app.state.context
    return context


async def get_settings(request: Request) -> Settings:
    """The app's settings."""
    settings: Settings = request.app.state.settings
    return settings


ContextDep = Annotated[ServiceContext, Depends(get_context)]
SettingsDep = Annotated[Settings, Depends(get_settings)]


_PRINCIPAL = "demoshape.principal"


async def authenticate(request: Request) -> None:
    """Accept ``DEMOSHAPE_API_TOKEN`` (the admin) or an issued, unexpired token
    (:func:`principal_for`); otherwise 401.

    Runs on the event loop: the environment's token needs no database look-up. The context
    and settings are read from the app, not as dependencies: every experimenter request
    runs this, and each sub-dependency costs FastAPI a resolution. Who the token speaks for
    is kept on the request for :func:`current_principal`.
    """
    context: ServiceContext = request.app.state.context
    settings: Settings = request.app.state.settings
    challenge = {"WWW-Authenticate": "Bearer"}
    credentials = await _bearer(request)
    if credentials is None or credentials.scheme.lower() != "bearer":
        raise HTTPException(401, "this route needs 'Authorization: Bearer <token>'", challenge)
    principal = await principal_for(context, settings, credentials.credentials)
    if principal is None:
        raise HTTPException(401, "unknown, expired or revoked token", challenge)
    request.scope[_PRINCIPAL] = principal


async def principal_for(
    context: ServiceContext, settings: Settings, token: str
) -> Principal | None:
    """Whom ``token`` speaks for: the admin for ``DEMOSHAPE_API_TOKEN``, an issued token's
    user while it is unexpired and unrevoked, or ``None``."""
    if settings.api_token and hmac.compare_digest(token.encode(), settings.api_token.encode()):
        return accounts.ENVIRONMENT
    return await run_transaction(context, accounts.principal_of, token)


async def token_accepted(context: ServiceContext, settings: Settings, token: str) -> bool:
    """Whether ``token`` admits its bearer (see :func:`principal_for`)."""
    return await principal_for(context, settings, token) is not None


async def require_experimenter(
    request: Request,
    credentials: Annotated[HTTPAuthorizationCredentials | None, Depends(_bearer)],
) -> None:
    """The route needs an experimenter's token (``Authorization: Bearer``); otherwise 401.

    :class:`~demoshape.web.routing.ApiRoute` authenticates before the body is read, so this
    finds the request authenticated; ``credentials`` puts the scheme in the OpenAPI document.
    """
    if _PRINCIPAL not in request.scope:
        await authenticate(request)


Experimenter = Depends(require_experimenter)


async def current_principal(request: Request, _: Annotated[None, Experimenter]) -> Principal:
    """Who the request's (authenticated) token speaks for."""
    principal: Principal = request.scope[_PRINCIPAL]
    return principal


CurrentPrincipal = Annotated[Principal, Depends(current_principal)]


async def require_admin(principal: CurrentPrincipal) -> None:
    """The route needs an admin's token (accounts, every token, protocols, erasure): an
    experimenter's answers 403."""
    if not principal.admin:
        raise HTTPException(403, "this needs an admin's token; an experimenter's is not enough")


Admin = Depends(require_admin)


async def current_actor(
    request: Request,
    credentials: Annotated[HTTPAuthorizationCredentials | None, Depends(_bearer)],
) -> str:
    """Who the request's (authenticated) token speaks for, as an audit records it."""
    settings: Settings = request.app.state.settings
    token = "" if credentials is None else credentials.credentials
    if settings.api_token and hmac.compare_digest(token.encode(), settings.api_token.encode()):
        return erasure.ENVIRONMENT_TOKEN
    return await run_transaction(request.app.state.context, erasure.token_actor, token)


Actor = Annotated[str, Depends(current_actor)]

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
