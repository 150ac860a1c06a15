"""Accounts for the command line: add, list, change a password, remove.

A password is hashed before the write transaction begins, so the stations never wait on the
hash; the price is a hash wasted when the write then refuses (a taken name).
"""

from __future__ import annotations

from demoshape.services.accounts import PASSWORD_HASHING
from demoshape.services.context import ServiceContext
from demoshape.store import accounts
from demoshape.store.accounts import Role, UserInfo
from demoshape.store.passwords import check_new_password
from demoshape.study.errors import StateConflictError


def _hash(context: ServiceContext, password: str) -> str:
    check_new_password(password)
    with PASSWORD_HASHING:
        return context.passwords.hash(password)


def add(context: ServiceContext, username: str, password: str, role: Role) -> UserInfo:
    """A new account with ``role``; its password has at least 12 characters. The first
    account is an admin: start-up creates the admin only while there is no account at all."""
    password_hash = _hash(context, password)
    with context.database.writing() as session:
        if role != accounts.ADMIN and accounts.first_admin(session) is None:
            raise StateConflictError(
                "there is no admin yet: add one first (--admin), or start the server once"
            )
        return accounts.add_user(session, username, password_hash, role, context.clock())


def listed(context: ServiceContext) -> list[UserInfo]:
    """Every account, oldest first."""
    with context.database.reading() as session:
        return accounts.users(session)


def change_password(context: ServiceContext, username: str, password: str) -> int:
    """Give ``username`` a new password and revoke every token of theirs (how many) in the
    same transaction: whoever learnt the old password keeps no credential from it."""
    password_hash = _hash(context, password)
    with context.database.writing() as session:
        user = accounts.find_user(session, username)
        accounts.replace_hash(session, user.id, None, password_hash)
        revoked = accounts.revoke_tokens_of(session, user.id)
    context.revocations.notify()
    return revoked


def remove(context: ServiceContext, username: str) -> int:
    """Delete the account and revoke its tokens (how many); never the last admin."""
    with context.database.writing() as session:
        revoked = accounts.remove_user(session, username)
    context.revocations.notify()
    return revoked
