"""Queries and writes over refused entries (throws the server would not store).

Closing one is a conditional UPDATE (``closed_at IS NULL``) whose row count says whether this
transaction closed it, so two stations dealing with the same refusal at once cannot both
succeed, on either backend, without a lock held across the request.
"""

from __future__ import annotations

from collections.abc import Sequence
from datetime import datetime

from sqlalchemy import select, update
from sqlalchemy.orm import Session

from demoshape.store.models import Participant, RefusedEntry


def refused_entry(session: Session, refusal_id: int) -> RefusedEntry | None:
    """The refused entry with ``refusal_id``."""
    return session.get(RefusedEntry, refusal_id)


def refused_entry_by_key(session: Session, participant_id: int, key: str) -> RefusedEntry | None:
    """The participant's refused entry recorded for the queued entry ``key``, if any."""
    query = select(RefusedEntry).where(
        RefusedEntry.participant_id == participant_id, RefusedEntry.idempotency_key == key
    )
    return session.scalars(query).first()


def open_refused_entries(session: Session, participant_id: int) -> Sequence[RefusedEntry]:
    """The participant's refused entries nobody has dealt with yet, oldest first."""
    query = select(RefusedEntry).where(
        RefusedEntry.participant_id == participant_id, RefusedEntry.closed_at.is_(None)
    )
    return session.scalars(query.order_by(RefusedEntry.id)).all()


def study_refused_entries(session: Session, study_id: int) -> Sequence[RefusedEntry]:
    """Every refused entry of the study's participants (open and closed), oldest first."""
    query = (
        select(RefusedEntry)
        .join(Participant, Participant.id == RefusedEntry.participant_id)
        .where(Participant.study_id == study_id)
        .order_by(RefusedEntry.id)
    )
    return session.scalars(query).all()


def close_refused_entry(
    session: Session,
    refusal_id: int,
    closed_at: datetime,
    resolution: str,
    *,
    dismiss_reason: str | None = None,
    demonstration_id: int | None = None,
) -> bool:
    """Close an open refused entry; ``False`` when it was already closed (or is unknown)."""
    statement = (
        update(RefusedEntry)
        .where(RefusedEntry.id == refusal_id, RefusedEntry.closed_at.is_(None))
        .values(
            closed_at=closed_at,
            resolution=resolution,
            dismiss_reason=dismiss_reason,
            demonstration_id=demonstration_id,
        )
    )
    # On the connection: its result has a row count; objects loaded in ``session`` are stale.
    return bool(session.connection().execute(statement).rowcount == 1)
