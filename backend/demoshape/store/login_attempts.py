"""The login rate limit's counted attempts in the database, shared by every server process.

Attempts of one (address, username) key are counted one at a time: on PostgreSQL a
transaction-scoped advisory lock on the key's hash orders them (two processes cannot both
count the fifth attempt), on SQLite the write transaction's ``BEGIN IMMEDIATE`` does. Attempts
that left the window are deleted by whichever attempt comes next, skipping rows another
transaction holds, so pruning never waits on (or deadlocks with) another key's attempt.
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass
from datetime import datetime

from sqlalchemy import delete, select, text
from sqlalchemy.orm import Session

from demoshape.store.models import LoginAttempt


@dataclass(frozen=True)
class Counted:
    """The attempt was counted: its row (deleted again if it is given back)."""

    row: int


@dataclass(frozen=True)
class Refused:
    """The key has its full count in the window: when the oldest counted attempt started."""

    oldest: datetime


def _lock_key(session: Session, address: str, username: str) -> None:
    if session.get_bind().dialect.name != "postgresql":
        return
    digest = hashlib.sha256(f"{address}\0{username}".encode()).digest()
    key = int.from_bytes(digest[:8], "big", signed=True)
    session.execute(text("SELECT pg_advisory_xact_lock(:key)"), {"key": key})


def count_attempt(
    session: Session,
    address: str,
    username: str,
    now: datetime,
    since: datetime,
    max_attempts: int,
) -> Counted | Refused:
    """Count an attempt of the key at ``now`` unless it has ``max_attempts`` since ``since``."""
    _lock_key(session, address, username)
    stale = (
        select(LoginAttempt.id)
        .where(LoginAttempt.started_at <= since)
        .with_for_update(skip_locked=True)
        .scalar_subquery()
    )
    session.execute(delete(LoginAttempt).where(LoginAttempt.id.in_(stale)))
    started = session.scalars(
        select(LoginAttempt.started_at)
        .where(LoginAttempt.address == address, LoginAttempt.username == username)
        .where(LoginAttempt.started_at > since)
        .order_by(LoginAttempt.started_at)
    ).all()
    if len(started) >= max_attempts:
        return Refused(started[0])
    attempt = LoginAttempt(address=address, username=username, started_at=now)
    session.add(attempt)
    session.flush()
    return Counted(attempt.id)


def forget_attempts(session: Session, address: str, username: str) -> None:
    """Delete every counted attempt of the key (its credentials were right)."""
    session.execute(
        delete(LoginAttempt).where(
            LoginAttempt.address == address, LoginAttempt.username == username
        )
    )


def give_back(session: Session, row: int) -> None:
    """Delete one counted attempt (it ended in an error, not in wrong credentials)."""
    session.execute(delete(LoginAttempt).where(LoginAttempt.id == row))
