"""API tokens: minted for a user, listed, revoked (see ``store.accounts``).

A token mints tokens only for its own user (``DEMOSHAPE_API_TOKEN`` for the first admin); the
command line, which has the database, may choose any user. An experimenter sees and revokes
only their own tokens; someone else's answers 404 like a token that does not exist, so an id
says nothing about other users' tokens. The admin sees and revokes every token.

A token minted through the API always expires (:func:`expiry`): by default with the token
that minted it, so a 12-hour sign-in never becomes a permanent credential; one that does
not outlive that token is also revoked with it (a sign-out ends what the sign-in minted), and
a minting that races its token's revocation answers 409 rather than outlive it. The price: a
script that needs a long-lived token gets it from an admin (at most ``max_ttl_s``) or from
``demoshape token create`` on the machine, never from an experimenter's sign-in. Every
revocation wakes the 3D page's open sockets (:mod:`demoshape.services.revocations`).
"""

from __future__ import annotations

from datetime import datetime, timedelta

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


def expiry(
    now: datetime, principal: Principal, expires_in_s: int | None, max_ttl_s: int
) -> datetime:
    """When a token ``principal`` mints through the API expires: after ``expires_in_s`` if
    given, else with the principal's own token; never after the principal's token for an
    experimenter, and never more than ``max_ttl_s`` from ``now`` for anyone."""
    ceiling = now + timedelta(seconds=max_ttl_s)
    minter = principal.expires_at
    bound = ceiling if minter is None else min(minter, ceiling)
    if expires_in_s is None:
        return bound
    return min(now + timedelta(seconds=expires_in_s), ceiling if principal.admin else bound)


def mint(
    context: ServiceContext,
    principal: Principal,
    name: str,
    expires_in_s: int | None,
    max_ttl_s: int,
) -> IssuedToken:
    """A new named token for the principal's own user, expiring as :func:`expiry` says and,
    unless it outlives the principal's token (an admin's), revoked with that token."""
    now = context.clock()
    expires_at = expiry(now, principal, expires_in_s, max_ttl_s)
    minter = principal.expires_at
    bound = minter is None or expires_at <= minter
    minted_by = principal.token_id if bound else None
    with context.database.writing() as session:
        if minted_by is not None and not accounts.token_held(session, minted_by):
            raise StateConflictError("the token this request was sent with was just revoked")
        user_id = principal.user_id if principal.user_id is not None else _admin_id(session)
        token_id, token = accounts.issue_token(session, name, user_id, now, expires_at, minted_by)
    return IssuedToken(token_id, token, name, expires_at)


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
    context.revocations.notify()


def logout(context: ServiceContext, principal: Principal) -> None:
    """Revoke the token the principal signed in with."""
    if principal.token_id is None:
        raise StateConflictError("the server's DEMOSHAPE_API_TOKEN cannot be revoked")
    revoke(context, principal.token_id)
