"""Accounts and API tokens in the database: users with a role, tokens stored as sha256.

The password hashes themselves are made and checked by :mod:`demoshape.store.passwords`,
outside these transactions. A revoked token's row is deleted, with the rows of the tokens
minted with it (the erasure audit keeps the
token's and user's names as text, so nothing refers to it); an expired one stays until it is
revoked, so ``token list`` shows it with its expiry. A token without a user speaks for the
first admin.
"""

from __future__ import annotations

import hashlib
import secrets
from dataclasses import dataclass
from datetime import datetime
from typing import Literal

from sqlalchemy import delete, func, select, update
from sqlalchemy.orm import Session

from demoshape.store import repositories as repo
from demoshape.store.models import ApiToken, User
from demoshape.study.errors import InvalidInputError, NotFoundError, StateConflictError

Role = Literal["admin", "experimenter"]
ADMIN: Role = "admin"
EXPERIMENTER: Role = "experimenter"


def token_digest(token: str) -> str:
    """The sha256 under which a token is stored."""
    return hashlib.sha256(token.encode()).hexdigest()


def ensure_admin(session: Session, username: str, password_hash: str, now: datetime) -> bool:
    """Create the admin when there is no account yet; whether it was created now."""
    if repo.user_count(session) > 0:
        return False
    session.add(User(username=username, password_hash=password_hash, role=ADMIN, created_at=now))
    return True


@dataclass(frozen=True)
class Credentials:
    """What a login checks a password against."""

    user_id: int
    username: str
    password_hash: str


def credentials_of(session: Session, username: str) -> Credentials | None:
    """The account's id, name and password hash, if there is such an account."""
    user = repo.user_by_name(session, username)
    if user is None:
        return None
    return Credentials(user.id, user.username, user.password_hash)


def replace_hash(session: Session, user_id: int, old: str | None, new: str) -> bool:
    """Store ``new`` as the user's hash (only if it is still ``old``, unless ``old`` is None)."""
    statement = update(User).where(User.id == user_id)
    if old is not None:
        statement = statement.where(User.password_hash == old)
    return session.connection().execute(statement.values(password_hash=new)).rowcount == 1


@dataclass(frozen=True)
class UserInfo:
    """An account as listed: never its hash."""

    id: int
    username: str
    role: str
    created_at: datetime


def add_user(
    session: Session, username: str, password_hash: str, role: Role, now: datetime
) -> UserInfo:
    """A new account; 'already exists' as invalid input."""
    if repo.user_by_name(session, username) is not None:
        raise InvalidInputError("username", f"there is already a user {username!r}")
    user = User(username=username, password_hash=password_hash, role=role, created_at=now)
    session.add(user)
    session.flush()
    return UserInfo(user.id, user.username, user.role, user.created_at)


def users(session: Session) -> list[UserInfo]:
    """Every account, oldest first."""
    rows = session.scalars(select(User).order_by(User.id))
    return [UserInfo(u.id, u.username, u.role, u.created_at) for u in rows]


def find_user(session: Session, username: str) -> User:
    """The account called ``username``; :class:`NotFoundError` if there is none."""
    user = repo.user_by_name(session, username)
    if user is None:
        raise NotFoundError(f"there is no user {username!r}")
    return user


def first_admin(session: Session) -> User | None:
    """The oldest admin: whom ``DEMOSHAPE_API_TOKEN`` and a token without a user speak for."""
    return session.scalars(select(User).where(User.role == ADMIN).order_by(User.id)).first()


def remove_user(session: Session, username: str) -> int:
    """Delete the account and its tokens (how many); never the last admin."""
    user = find_user(session, username)
    if user.role == ADMIN:
        admins = session.scalar(select(func.count()).select_from(User).where(User.role == ADMIN))
        if admins == 1:
            raise StateConflictError(f"{username!r} is the last admin: add another admin first")
    revoked = revoke_tokens_of(session, user.id)
    session.delete(user)
    return revoked


def revoke_tokens_of(session: Session, user_id: int) -> int:
    """Delete every token of the user; how many."""
    statement = delete(ApiToken).where(ApiToken.user_id == user_id)
    return int(session.connection().execute(statement).rowcount)


@dataclass(frozen=True)
class Grant:
    """What a token speaks for: its id and name, its user (``None``: the first admin's), the
    user's role, and when it expires (``None``: never)."""

    token_id: int
    token_name: str
    user_id: int | None
    username: str | None
    role: str
    expires_at: datetime | None


def grant_of(session: Session, token: str) -> Grant | None:
    """The grant of an issued ``token``, or ``None``; expiry is the caller's to check."""
    row = session.execute(
        select(ApiToken, User)
        .outerjoin(User, User.id == ApiToken.user_id)
        .where(ApiToken.token_sha256 == token_digest(token))
    ).first()
    if row is None:
        return None
    issued, user = row
    if user is None:
        return Grant(issued.id, issued.name, None, None, ADMIN, issued.expires_at)
    return Grant(issued.id, issued.name, user.id, user.username, user.role, issued.expires_at)


def token_held(session: Session, token_id: int) -> bool:
    """Whether the token still exists, locking its row until the transaction ends (so it
    cannot be revoked before a token minted with it is stored)."""
    held = select(ApiToken.id).where(ApiToken.id == token_id).with_for_update()
    return session.scalar(held) is not None


def issue_token(
    session: Session,
    name: str,
    user_id: int | None,
    now: datetime,
    expires_at: datetime | None,
    minted_by: int | None = None,
) -> tuple[int, str]:
    """A new API token's id and value (the only time the value is known); revoked with the
    token ``minted_by`` when given."""
    token = secrets.token_urlsafe(32)
    row = ApiToken(
        token_sha256=token_digest(token),
        name=name,
        user_id=user_id,
        created_at=now,
        expires_at=expires_at,
        minted_by=minted_by,
    )
    session.add(row)
    session.flush()
    return row.id, token


@dataclass(frozen=True)
class TokenInfo:
    """A token as listed: never its value or its hash."""

    id: int
    name: str
    user: str | None
    created_at: datetime
    expires_at: datetime | None


def tokens(session: Session, user_id: int | None = None) -> list[TokenInfo]:
    """Every token (or only ``user_id``'s), oldest first."""
    query = select(ApiToken, User.username).outerjoin(User, User.id == ApiToken.user_id)
    if user_id is not None:
        query = query.where(ApiToken.user_id == user_id)
    rows = session.execute(query.order_by(ApiToken.id))
    return [TokenInfo(t.id, t.name, name, t.created_at, t.expires_at) for t, name in rows]


def revoke_token(session: Session, token_id: int, user_id: int | None = None) -> None:
    """Delete the token (only if it is ``user_id``'s, when given) and the tokens minted with
    it, theirs too; 404 if there is none."""
    statement = delete(ApiToken).where(ApiToken.id == token_id)
    if user_id is not None:
        statement = statement.where(ApiToken.user_id == user_id)
    if not session.connection().execute(statement).rowcount:
        raise NotFoundError(f"there is no token {token_id}")
    _revoke_minted_by(session, [token_id])


def _revoke_minted_by(session: Session, token_ids: list[int]) -> None:
    """Delete the tokens minted with ``token_ids``, and so on down (each row once)."""
    while token_ids:
        minted = select(ApiToken.id).where(ApiToken.minted_by.in_(token_ids))
        token_ids = list(session.scalars(minted))
        if token_ids:
            session.connection().execute(delete(ApiToken).where(ApiToken.id.in_(token_ids)))
