"""The participant's questionnaire, reached by the token in their link: read it, submit it once."""

from __future__ import annotations

from collections.abc import Mapping

from demoshape.services.context import ServiceContext
from demoshape.services.lookups import participant_by_token
from demoshape.services.session_state import (
    advance,
    cached_snapshot,
    checked,
    committed,
    read_records,
)
from demoshape.store import repositories as repo
from demoshape.store.models import QuestionnaireResponse
from demoshape.study.questionnaire import checked_answers
from demoshape.study.session import check_questionnaire_open
from demoshape.study.shapes import AnswersRecord
from demoshape.study.snapshot import SessionSnapshot


def questionnaire(
    context: ServiceContext, token: str
) -> tuple[SessionSnapshot, AnswersRecord | None]:
    """The participant behind a questionnaire link, and their answers if submitted."""
    with context.database.reading() as session:
        participant = participant_by_token(session, token)
        response = repo.questionnaire_response(session, participant.id)
        return cached_snapshot(context, session, participant), response


def submit_questionnaire(
    context: ServiceContext, token: str, answers: Mapping[str, int]
) -> tuple[SessionSnapshot, AnswersRecord]:
    """Store the participant's one submission (every item is required); the session after
    it, and the stored answers."""
    with context.database.writing() as session:
        participant = participant_by_token(session, token, lock=True)
        records = context.records.get(participant.id, participant.lock_version)
        if records is None:
            records = read_records(session, participant)
        view = checked(context, session, records, None).view
        participant = records.participant
        items = check_questionnaire_open(view, records.answered)
        response = QuestionnaireResponse(
            participant_id=participant.id,
            answers=checked_answers(items, answers),
            submitted_at=context.clock(),
        )
        session.add(response)
        advance(session, participant)
    records.answered = True
    return committed(context, records, participant), response
