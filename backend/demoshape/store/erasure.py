"""Deleting a participant's rows for an erasure.

The rows go in the order their foreign keys need (refused entries point at demonstrations,
everything at the participant). What the deleted rows leave in the database's files is
:mod:`demoshape.store.scrub`'s business.
"""

from __future__ import annotations

from sqlalchemy import delete, func, select
from sqlalchemy.orm import Session

from demoshape.store.models import (
    ApiToken,
    BriefingShown,
    Demographics,
    Demonstration,
    Erasure,
    Participant,
    QuestionnaireExclusion,
    QuestionnaireResponse,
    RefusedEntry,
    SessionEvent,
    User,
)

# Children first: each table's rows only point at rows of the tables after it.
_PARTICIPANT_TABLES = (
    RefusedEntry,
    Demonstration,
    SessionEvent,
    BriefingShown,
    QuestionnaireExclusion,
    QuestionnaireResponse,
    Demographics,
)


ERASED_TABLES = tuple(m.__tablename__ for m in (*_PARTICIPANT_TABLES, Participant))
"""The tables an erasure deletes rows from, which a scrub rewrites."""


def delete_participant_rows(session: Session, participant_id: int) -> dict[str, int]:
    """Delete the participant and everything recorded about them: rows deleted per table."""
    connection = session.connection()
    deleted: dict[str, int] = {}
    for model in _PARTICIPANT_TABLES:
        statement = delete(model).where(model.participant_id == participant_id)
        deleted[model.__tablename__] = int(connection.execute(statement).rowcount)
    statement = delete(Participant).where(Participant.id == participant_id)
    deleted[Participant.__tablename__] = int(connection.execute(statement).rowcount)
    return deleted


def participant_id_by_code(session: Session, code: str) -> int | None:
    """The id of the participant with pseudonymous ``code``, if any."""
    return session.scalar(select(Participant.id).where(Participant.code == code))


def highest_ordinal(session: Session, study_id: int) -> int:
    """The highest enrolment number the study has given out, erased participants' included."""
    live = select(func.max(Participant.ordinal)).where(Participant.study_id == study_id)
    erased = select(func.max(Erasure.ordinals_issued)).where(Erasure.study_id == study_id)
    return max(int(session.scalar(live) or 0), int(session.scalar(erased) or 0))


def highest_participant_id(session: Session) -> int:
    """The highest participant id given out so far, erased participants' included."""
    live = int(session.scalar(select(func.max(Participant.id))) or 0)
    erased = int(session.scalar(select(func.max(Erasure.participant_ids_issued))) or 0)
    return max(live, erased)


def token_owner(session: Session, digest: str) -> tuple[str, str | None] | None:
    """The name of the issued token with sha256 ``digest`` and its user's name, if any."""
    token = session.scalars(select(ApiToken).where(ApiToken.token_sha256 == digest)).first()
    if token is None:
        return None
    user = None if token.user_id is None else session.get(User, token.user_id)
    return token.name, None if user is None else user.username
