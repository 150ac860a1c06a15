"""The login rate limit's counted attempts in the database, shared by every server process.

An attempt is counted under several windows at once (its (address, username) pair, its username
and its address: see :mod:`demoshape.services.login_limits`). Attempts of one username, and of
one address, are counted one at a time: on PostgreSQL transaction-scoped advisory locks on the
username's and then the address's hash order them (two processes cannot both count the last
attempt a window allows; always taken in that order, so two attempts never wait on each other
in a cycle), on SQLite the write transaction's ``BEGIN IMMEDIATE`` does. Attempts that left the
longest window are deleted by whichever attempt comes next, skipping rows another transaction
holds, so pruning never waits on (or deadlocks with) another key's attempt.
"""

from __future__ import annotations

import hashlib
from collections.abc import Sequence
from dataclasses import dataclass
from datetime import datetime
from typing import Literal

from sqlalchemy import ColumnElement, delete, select, text
from sqlalchemy.orm import Session

from demoshape.store.models import LoginAttempt

Scope = Literal["address and username", "username", "address"]


@dataclass(frozen=True)
class Window:
    """At most ``max_attempts`` attempts of the key of ``scope`` started after ``since``."""

    scope: Scope
    since: datetime
    max_attempts: int


@dataclass(frozen=True)
class Counted:
    """The attempt was counted: its row (deleted again if it is given back)."""

    row: int


@dataclass(frozen=True)
class Refused:
    """Some windows are full: each one's scope and its attempts' start times, oldest first."""

    full: tuple[tuple[Scope, tuple[datetime, ...]], ...]


def _lock(session: Session, name: str) -> None:
    digest = hashlib.sha256(name.encode()).digest()
    key = int.from_bytes(digest[:8], "big", signed=True)
    session.execute(text("SELECT pg_advisory_xact_lock(:key)"), {"key": key})


def _lock_keys(session: Session, address: str, username: str) -> None:
    if session.get_bind().dialect.name != "postgresql":
        return
    _lock(session, f"login username\0{username}")
    _lock(session, f"login address\0{address}")


def _of(scope: Scope, address: str, username: str) -> list[ColumnElement[bool]]:
    same_address = LoginAttempt.address == address
    same_username = LoginAttempt.username == username
    if scope == "username":
        return [same_username]
    if scope == "address":
        return [same_address]
    return [same_address, same_username]


def count_attempt(
    session: Session, address: str, username: str, now: datetime, windows: Sequence[Window]
) -> Counted | Refused:
    """Count an attempt of ``username`` from ``address`` at ``now`` unless a window is full."""
    _lock_keys(session, address, username)
    stale = (
        select(LoginAttempt.id)
        .where(LoginAttempt.started_at <= min(window.since for window in windows))
        .with_for_update(skip_locked=True)
        .scalar_subquery()
    )
    session.execute(delete(LoginAttempt).where(LoginAttempt.id.in_(stale)))
    full = []
    for window in windows:
        started = session.scalars(
            select(LoginAttempt.started_at)
            .where(*_of(window.scope, address, username), LoginAttempt.started_at > window.since)
            .order_by(LoginAttempt.started_at)
        ).all()
        if len(started) >= window.max_attempts:
            full.append((window.scope, tuple(started)))
    if full:
        return Refused(tuple(full))
    attempt = LoginAttempt(address=address, username=username, started_at=now)
    session.add(attempt)
    session.flush()
    return Counted(attempt.id)


def forget_attempts(session: Session, address: str, username: str) -> None:
    """Delete every counted attempt of the pair (its credentials were right)."""
    session.execute(
        delete(LoginAttempt).where(
            LoginAttempt.address == address, LoginAttempt.username == username
        )
    )


def give_back(session: Session, row: int) -> None:
    """Delete one counted attempt (it ended in an error, not in wrong credentials)."""
    session.execute(delete(LoginAttempt).where(LoginAttempt.id == row))
