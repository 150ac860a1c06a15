"""Sign-in and authentication: who a token speaks for (see ``store.accounts``).

A login reserves a place in the password checks' queue first (:mod:`password_checks`: a full
queue answers at once, before any database work), counts the attempt under the rate limit
(:mod:`login_limits`) and reads the account in a read transaction, checks the password on the
checks' own thread outside any transaction, awaited without holding a request's thread, and
writes only the new token (and, for a hash with older parameters, the new hash), so a flood of
wrong passwords never holds the write lock the stations' throws queue on, nor the threads
their routes run on. The password hashes (Argon2id, about 60 ms of one core and 19 MiB each:
see :mod:`demoshape.store.passwords`) also take turns with the command line's on
``PASSWORD_HASHING``. Authentication reads the token's row on every request, with no cache,
so a revoked or expired token is refused at once everywhere.
"""

from __future__ import annotations

import secrets
import threading
from dataclasses import dataclass
from datetime import datetime, timedelta
from functools import partial

from demoshape.services.context import ServiceContext
from demoshape.services.login_limits import Attempt, TooManyAttempts
from demoshape.services.password_checks import ChecksBusy, ChecksBusyError
from demoshape.services.transactions import run_transaction
from demoshape.store import accounts
from demoshape.store.accounts import ADMIN, Credentials
from demoshape.store.passwords import PasswordHashing

PASSWORD_HASHING = threading.Lock()


class _WrongCredentialsError(Exception):
    """No such account, or not its password."""


@dataclass(frozen=True)
class IssuedToken:
    """A new token: its id, its value (shown once), its name and when it expires."""

    id: int
    token: str
    name: str
    expires_at: datetime | None


@dataclass(frozen=True)
class Principal:
    """Who a request's token speaks for: a user and their role, or (``user_id`` None) the
    first admin, for ``DEMOSHAPE_API_TOKEN`` (``token_id`` None) or a token without a user;
    and when that token expires (``None``: never)."""

    role: str
    user_id: int | None
    username: str | None
    token_id: int | None
    token_name: str | None
    expires_at: datetime | None

    @property
    def admin(self) -> bool:
        """Whether the role is ``admin``."""
        return self.role == ADMIN


ENVIRONMENT = Principal(ADMIN, None, None, None, None, None)
"""The principal of ``DEMOSHAPE_API_TOKEN``: the admin."""


@dataclass(frozen=True)
class AdminSetup:
    """Whether the admin was created now; ``generated_password`` when none was given."""

    created: bool
    generated_password: str | None


def ensure_admin(context: ServiceContext, username: str, password: str | None) -> AdminSetup:
    """Create the admin when there is no account yet (generating a password if none given)."""
    with context.database.reading() as session:
        if accounts.users(session):
            return AdminSetup(created=False, generated_password=None)
    generated = None
    if password is None:
        generated = password = secrets.token_urlsafe(12)
    password_hash = context.passwords.hash(password)
    with context.database.writing() as session:
        created = accounts.ensure_admin(session, username, password_hash, context.clock())
    return AdminSetup(created, generated if created else None)


def password_is(context: ServiceContext, username: str, password: str) -> bool:
    """Whether ``password`` is ``username``'s (``False`` without such an account)."""
    with context.database.reading() as session:
        credentials = accounts.credentials_of(session, username)
    stored = None if credentials is None else credentials.password_hash
    with PASSWORD_HASHING:
        return context.passwords.matches(password, stored) and credentials is not None


@dataclass(frozen=True)
class _Begun:
    """A counted attempt and the account it names (``None``: no such account)."""

    attempt: Attempt
    credentials: Credentials | None


def _begin(context: ServiceContext, address: str, username: str) -> _Begun | TooManyAttempts:
    """Count the attempt (or refuse it) and read the account it names."""
    attempt = context.login_limiter.begin(address, username)
    if isinstance(attempt, TooManyAttempts):
        return attempt
    try:
        with context.database.reading() as session:
            credentials = accounts.credentials_of(session, username)
    except BaseException:
        context.login_limiter.give_back(attempt)
        raise
    return _Begun(attempt, credentials)


def _checked(
    passwords: PasswordHashing, credentials: Credentials | None, password: str
) -> tuple[Credentials, str]:
    """The account and the hash now to be stored for it, or :class:`_WrongCredentialsError`."""
    stored = None if credentials is None else credentials.password_hash
    with PASSWORD_HASHING:
        matches = passwords.matches(password, stored)
        if credentials is None or not matches:
            raise _WrongCredentialsError()
        upgrade = passwords.needs_rehash(credentials.password_hash)
        return credentials, passwords.hash(password) if upgrade else credentials.password_hash


def _give_back(context: ServiceContext, attempt: Attempt) -> None:
    context.login_limiter.give_back(attempt)


def _issue(
    context: ServiceContext, credentials: Credentials, attempt: Attempt, new_hash: str, ttl_s: int
) -> IssuedToken:
    """Forget the pair's failures and write the new token (and the new hash, if any)."""
    context.login_limiter.succeeded(attempt)
    name = f"login {credentials.username}"
    now = context.clock()
    expires_at = now + timedelta(seconds=ttl_s)
    with context.database.writing() as session:
        if new_hash != credentials.password_hash:
            accounts.replace_hash(session, credentials.user_id, credentials.password_hash, new_hash)
        token_id, token = accounts.issue_token(session, name, credentials.user_id, now, expires_at)
    return IssuedToken(token_id, token, name, expires_at)


async def login(
    context: ServiceContext, address: str, username: str, password: str, ttl_s: int
) -> IssuedToken | TooManyAttempts | ChecksBusy | None:
    """A new token valid for ``ttl_s`` if the credentials are right, ``None`` if not, the
    rate limit's refusal for ``username`` tried from ``address``, or :class:`ChecksBusy` when
    the password checks' queue cannot take the check (the attempt then does not count). A
    hash with older parameters is replaced by one with the current parameters. A login whose
    client goes away while its check runs counts as a wrong one."""
    slot = context.password_checks.reserve()
    if slot is None:
        return ChecksBusy()
    try:
        begun = await run_transaction(context, _begin, address, username)
        if isinstance(begun, TooManyAttempts):
            return begun
        try:
            credentials, new_hash = await slot.run(
                partial(_checked, context.passwords, begun.credentials, password)
            )
        except _WrongCredentialsError:
            return None
        except ChecksBusyError:
            await run_transaction(context, _give_back, begun.attempt)
            return ChecksBusy()
        except Exception:
            await run_transaction(context, _give_back, begun.attempt)
            raise
    finally:
        slot.release()
    return await run_transaction(context, _issue, credentials, begun.attempt, new_hash, ttl_s)


def principal_of(context: ServiceContext, token: str) -> Principal | None:
    """Who an issued, unexpired ``token`` speaks for; ``None`` for any other token."""
    with context.database.reading() as session:
        grant = accounts.grant_of(session, token)
    if grant is None or (grant.expires_at is not None and grant.expires_at <= context.clock()):
        return None
    return Principal(
        grant.role,
        grant.user_id,
        grant.username,
        grant.token_id,
        grant.token_name,
        grant.expires_at,
    )
