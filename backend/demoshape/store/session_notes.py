"""Queries over what is noted beside a session: briefings shown, questionnaire exclusions.

Neither is read by the session's derivation, so neither advances a participant's lock version.
"""

from __future__ import annotations

from collections.abc import Sequence

from sqlalchemy import select
from sqlalchemy.orm import Session

from demoshape.store.models import BriefingShown, Participant, QuestionnaireExclusion


def briefing_shown(session: Session, participant_id: int, step_index: int) -> BriefingShown | None:
    """The record of the briefing shown at the participant's step ``step_index``, if any."""
    query = select(BriefingShown).where(
        BriefingShown.participant_id == participant_id, BriefingShown.step_index == step_index
    )
    return session.scalars(query).first()


def briefings_shown(session: Session, participant_id: int) -> Sequence[BriefingShown]:
    """The briefings shown to the participant's experimenter, by step."""
    query = select(BriefingShown).where(BriefingShown.participant_id == participant_id)
    return session.scalars(query.order_by(BriefingShown.step_index)).all()


def study_briefings_shown(session: Session, study_id: int) -> Sequence[BriefingShown]:
    """Every briefing shown in the study, by participant and step."""
    query = (
        select(BriefingShown)
        .join(Participant, Participant.id == BriefingShown.participant_id)
        .where(Participant.study_id == study_id)
        .order_by(BriefingShown.participant_id, BriefingShown.step_index)
    )
    return session.scalars(query).all()


def exclusions(session: Session, participant_id: int) -> Sequence[QuestionnaireExclusion]:
    """The decisions on the participant's questionnaire answer, oldest first."""
    query = select(QuestionnaireExclusion).where(
        QuestionnaireExclusion.participant_id == participant_id
    )
    return session.scalars(query.order_by(QuestionnaireExclusion.id)).all()


def study_exclusions(session: Session, study_id: int) -> Sequence[QuestionnaireExclusion]:
    """Every decision on the study's questionnaire answers, oldest first."""
    query = (
        select(QuestionnaireExclusion)
        .join(Participant, Participant.id == QuestionnaireExclusion.participant_id)
        .where(Participant.study_id == study_id)
        .order_by(QuestionnaireExclusion.id)
    )
    return session.scalars(query).all()
