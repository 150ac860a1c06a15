"""Experimenter accounts and API tokens: scrypt password hashes, tokens stored as sha256."""

from __future__ import annotations

import hashlib
import hmac
import secrets
from dataclasses import dataclass

from sqlalchemy.orm import Session

from demoshape.store import repositories as repo
from demoshape.store.models import ApiToken, User
from demoshape.store.types import utc_now

_SCRYPT = {"n": 2**14, "r": 8, "p": 1}


def hash_password(password: str) -> str:
    """A salted scrypt hash of ``password``, as ``scrypt$<salt hex>$<hash hex>``."""
    salt = secrets.token_bytes(16)
    digest = hashlib.scrypt(password.encode(), salt=salt, **_SCRYPT)
    return f"scrypt${salt.hex()}${digest.hex()}"


def password_matches(password: str, stored: str) -> bool:
    """Whether ``password`` hashes to ``stored``."""
    scheme, salt, expected = stored.split("$")
    if scheme != "scrypt":
        return False
    digest = hashlib.scrypt(password.encode(), salt=bytes.fromhex(salt), **_SCRYPT)
    return hmac.compare_digest(digest.hex(), expected)


def token_digest(token: str) -> str:
    """The sha256 under which a token is stored."""
    return hashlib.sha256(token.encode()).hexdigest()


@dataclass(frozen=True)
class AdminSetup:
    """Whether the admin was created now; ``generated_password`` when none was given."""

    created: bool
    generated_password: str | None


def ensure_admin(session: Session, username: str, password: str | None) -> AdminSetup:
    """Create the admin when there is no account yet (generating a password if none given)."""
    if repo.user_count(session) > 0:
        return AdminSetup(created=False, generated_password=None)
    generated = None
    if password is None:
        generated = password = secrets.token_urlsafe(12)
    session.add(
        User(username=username, password_hash=hash_password(password), created_at=utc_now())
    )
    return AdminSetup(created=True, generated_password=generated)


def login(session: Session, username: str, password: str) -> User | None:
    """The account if the credentials are right."""
    user = repo.user_by_name(session, username)
    if user is None or not password_matches(password, user.password_hash):
        return None
    return user


def issue_token(session: Session, name: str, user: User | None = None) -> str:
    """A new API token (the only time its value is known)."""
    token = secrets.token_urlsafe(32)
    session.add(
        ApiToken(
            token_sha256=token_digest(token),
            name=name,
            user_id=None if user is None else user.id,
            created_at=utc_now(),
        )
    )
    return token


def token_known(session: Session, token: str) -> bool:
    """Whether ``token`` was issued."""
    return repo.token_by_sha256(session, token_digest(token)) is not None
