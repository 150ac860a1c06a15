"""Experimenter accounts and API tokens: scrypt password hashes, tokens stored as sha256.

A password is checked against an account's hash, or against ``DUMMY_HASH`` when there is no
such account, so that an unknown username costs the same scrypt work as a wrong password.
"""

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
# A hash in the stored form with a digest of zeros; an unknown account never matches anyway.
DUMMY_HASH = f"scrypt${'00' * 16}${'00' * 64}"


def hash_password(password: str) -> str:
    """A salted scrypt hash of ``password``, as ``scrypt$<salt hex>$<hash hex>``."""
    salt = secrets.token_bytes(16)
    digest = hashlib.scrypt(password.encode(), salt=salt, **_SCRYPT)
    return f"scrypt${salt.hex()}${digest.hex()}"


def password_matches(password: str, stored: str | None) -> bool:
    """Whether ``password`` hashes to ``stored`` (``None``: no account, hashed all the same)."""
    scheme, salt, expected = (DUMMY_HASH if stored is None else stored).split("$")
    if scheme != "scrypt":
        return False
    digest = hashlib.scrypt(password.encode(), salt=bytes.fromhex(salt), **_SCRYPT)
    return hmac.compare_digest(digest.hex(), expected) and stored is not None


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


def issue_token(session: Session, name: str, user_id: int | None = None) -> str:
    """A new API token (the only time its value is known)."""
    token = secrets.token_urlsafe(32)
    session.add(
        ApiToken(
            token_sha256=token_digest(token),
            name=name,
            user_id=user_id,
            created_at=utc_now(),
        )
    )
    return token


def token_known(session: Session, token: str) -> bool:
    """Whether ``token`` was issued."""
    return repo.token_by_sha256(session, token_digest(token)) is not None
