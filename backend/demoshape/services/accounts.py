"""Experimenter accounts and API tokens (see ``store.accounts``).

A login reads the account in a read transaction, checks the password outside any transaction
and writes only the new token, so a flood of wrong passwords never holds the write lock the
stations' throws queue on. The password hashes (scrypt, about 50 ms of one core each) take
turns on ``PASSWORD_HASHING``: a flood gets one core at most and the other stays the stations';
the price is that concurrent logins wait for each other's hashes (the rate limit of
:mod:`demoshape.services.login_limits` keeps that queue short).
"""

from __future__ import annotations

import threading
from dataclasses import dataclass

from demoshape.services.context import ServiceContext
from demoshape.services.login_limits import TooManyAttempts
from demoshape.store import accounts
from demoshape.store.accounts import AdminSetup

PASSWORD_HASHING = threading.Lock()


@dataclass(frozen=True)
class IssuedToken:
    """A new token's value (shown once) and its name."""

    token: str
    name: str


def ensure_admin(context: ServiceContext, username: str, password: str | None) -> AdminSetup:
    """Create the admin when there is no account yet (generating a password if none given)."""
    with context.database.writing() as session:
        return accounts.ensure_admin(session, username, password)


def login(
    context: ServiceContext, address: str, username: str, password: str
) -> IssuedToken | TooManyAttempts | None:
    """A new token if the credentials are right, ``None`` if not, or the rate limit's refusal
    for ``username`` tried from ``address``."""
    limiter = context.login_limiter
    attempt = limiter.begin(address, username)
    if isinstance(attempt, TooManyAttempts):
        return attempt
    try:
        with context.database.reading() as session:
            credentials = accounts.credentials_of(session, username)
        stored = None if credentials is None else credentials.password_hash
        with PASSWORD_HASHING:
            matches = accounts.password_matches(password, stored)
    except BaseException:
        limiter.give_back(attempt)
        raise
    if credentials is None or not matches:
        return None
    limiter.succeeded(attempt)
    name = f"login {credentials.username}"
    with context.database.writing() as session:
        return IssuedToken(accounts.issue_token(session, name, credentials.user_id), name)


def issue_token(context: ServiceContext, name: str) -> IssuedToken:
    """A new named API token for a script."""
    with context.database.writing() as session:
        return IssuedToken(accounts.issue_token(session, name), name)


def token_known(context: ServiceContext, token: str) -> bool:
    """Whether ``token`` was issued."""
    with context.database.reading() as session:
        return accounts.token_known(session, token)
