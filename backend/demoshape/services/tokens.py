"""API tokens: minted for a user, listed, revoked (see ``store.accounts``).

A token mints tokens only for its own user (``DEMOSHAPE_API_TOKEN`` for the first admin); the
command line, which has the database, may choose any user. An experimenter sees and revokes
only their own tokens; someone else's answers 404 like a token that does not exist, so an id
says nothing about other users' tokens. The admin sees and revokes every token.
"""

from __future__ import annotations

from datetime import timedelta

from sqlalchemy.orm import Session

from demoshape.services.accounts import IssuedToken, Principal
from demoshape.services.context import ServiceContext
from demoshape.store import accounts
from demoshape.store.accounts import TokenInfo
from demoshape.study.errors import StateConflictError

MAX_EXPIRY_S = 10 * 365 * 24 * 3600


def _issue(
    context: ServiceContext,
    session: Session,
    name: str,
    user_id: int | None,
    expires_in_s: int | None,
) -> IssuedToken:
    now = context.clock()
    expires_at = None if expires_in_s is None else now + timedelta(seconds=expires_in_s)
    token_id, token = accounts.issue_token(session, name, user_id, now, expires_at)
    return IssuedToken(token_id, token, name, expires_at)


def _admin_id(session: Session) -> int | None:
    # None before the first start has created the admin: such a token speaks for the first
    # admin all the same (see store.accounts.grant_of).
    admin = accounts.first_admin(session)
    return None if admin is None else admin.id


def mint(
    context: ServiceContext, principal: Principal, name: str, expires_in_s: int | None = None
) -> IssuedToken:
    """A new named token for the principal's own user (expiring after ``expires_in_s``)."""
    with context.database.writing() as session:
        user_id = principal.user_id if principal.user_id is not None else _admin_id(session)
        return _issue(context, session, name, user_id, expires_in_s)


def mint_for(
    context: ServiceContext, username: str | None, name: str, expires_in_s: int | None = None
) -> IssuedToken:
    """A new named token for ``username`` (default: the first admin), for the command line."""
    with context.database.writing() as session:
        user_id = (
            _admin_id(session) if username is None else accounts.find_user(session, username).id
        )
        return _issue(context, session, name, user_id, expires_in_s)


def listed(context: ServiceContext, principal: Principal | None = None) -> list[TokenInfo]:
    """The tokens ``principal`` may see: the admin's (or the command line's, ``None``) all."""
    with context.database.reading() as session:
        if principal is None or principal.admin:
            return accounts.tokens(session)
        return accounts.tokens(session, principal.user_id)


def revoke(context: ServiceContext, token_id: int, principal: Principal | None = None) -> None:
    """Revoke a token ``principal`` may see (``None``: the command line, any token)."""
    own = None if principal is None or principal.admin else principal.user_id
    with context.database.writing() as session:
        accounts.revoke_token(session, token_id, own)


def logout(context: ServiceContext, principal: Principal) -> None:
    """Revoke the token the principal signed in with."""
    if principal.token_id is None:
        raise StateConflictError("the server's DEMOSHAPE_API_TOKEN cannot be revoked")
    revoke(context, principal.token_id)
