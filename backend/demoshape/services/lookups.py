"""Rows by id inside a transaction, or a :class:`NotFoundError` naming what is missing."""

from __future__ import annotations

from sqlalchemy.orm import Session

from demoshape.store import repositories as repo
from demoshape.store.models import Participant, ProtocolVersion, Study
from demoshape.study.errors import NotFoundError


def find_study(session: Session, study_id: int, *, lock: bool = False) -> Study:
    """The study, its row held to the end of the transaction when ``lock``."""
    study = repo.locked_study(session, study_id) if lock else repo.study(session, study_id)
    if study is None:
        raise NotFoundError(f"there is no study {study_id}")
    return study


def latest_protocol(session: Session, study_id: int) -> ProtocolVersion:
    """The study's newest protocol version."""
    version = repo.latest_protocol(session, study_id)
    if version is None:
        raise NotFoundError(f"study {study_id} has no protocol")
    return version


def find_participant(session: Session, participant_id: int, *, lock: bool = False) -> Participant:
    """The participant, its row held to the end of the transaction when ``lock``."""
    participant = repo.participant(session, participant_id, lock=lock)
    if participant is None:
        raise NotFoundError(f"there is no participant {participant_id}")
    return participant


def participant_by_token(session: Session, token: str, *, lock: bool = False) -> Participant:
    """The participant whose questionnaire link carries ``token``."""
    participant = repo.participant_by_questionnaire_token(session, token, lock=lock)
    if participant is None:
        raise NotFoundError("this questionnaire link is not valid")
    return participant
