"""Experimenter accounts and API tokens, each operation one transaction (see ``store.accounts``)."""

from __future__ import annotations

from dataclasses import dataclass

from demoshape.services.context import ServiceContext
from demoshape.store import accounts
from demoshape.store.accounts import AdminSetup


@dataclass(frozen=True)
class IssuedToken:
    """A new token's value (shown once) and its name."""

    token: str
    name: str


def ensure_admin(context: ServiceContext, username: str, password: str | None) -> AdminSetup:
    """Create the admin when there is no account yet (generating a password if none given)."""
    with context.database.writing() as session:
        return accounts.ensure_admin(session, username, password)


def login(context: ServiceContext, username: str, password: str) -> IssuedToken | None:
    """A new token for the account if the credentials are right, else ``None``."""
    with context.database.writing() as session:
        user = accounts.login(session, username, password)
        if user is None:
            return None
        name = f"login {user.username}"
        return IssuedToken(accounts.issue_token(session, name, user), name)


def issue_token(context: ServiceContext, name: str) -> IssuedToken:
    """A new named API token for a script."""
    with context.database.writing() as session:
        return IssuedToken(accounts.issue_token(session, name), name)


def token_known(context: ServiceContext, token: str) -> bool:
    """Whether ``token`` was issued."""
    with context.database.reading() as session:
        return accounts.token_known(session, token)
