"""The participant's questionnaire, opened by the token in their link (and nothing else)."""

from __future__ import annotations

from typing import Annotated

from fastapi import APIRouter, Path

from demoshape.store.models import QuestionnaireResponse
from demoshape.study.session import State
from demoshape.study.snapshot import SessionSnapshot
from demoshape.web.blocking import run_transaction
from demoshape.web.deps import ServiceDep
from demoshape.web.schemas import LikertItemOut, QuestionnaireIn, QuestionnaireOut

router = APIRouter(prefix="/api/questionnaire", tags=["questionnaire"])

Token = Annotated[str, Path(min_length=8, max_length=64, pattern=r"^[A-Za-z0-9_-]+$")]


def _out(snapshot: SessionSnapshot, response: QuestionnaireResponse | None) -> QuestionnaireOut:
    protocol = snapshot.view.protocol
    questionnaire = protocol.questionnaire
    items = {} if questionnaire is None else {i.id: i.text for i in questionnaire.items}
    return QuestionnaireOut(
        participant_code=snapshot.participant.code,
        items=[
            LikertItemOut(id=i, text=items[i]) for i in snapshot.participant.questionnaire_order
        ],
        scale_min=1 if questionnaire is None else questionnaire.scale_min,
        scale_max=5 if questionnaire is None else questionnaire.scale_max,
        low_label="" if questionnaire is None else questionnaire.low_label,
        high_label="" if questionnaire is None else questionnaire.high_label,
        open=response is None and snapshot.view.state is State.QUESTIONNAIRE,
        submitted=response is not None,
        answers=None if response is None else dict(response.answers),
    )


@router.get("/{token}")
async def get_questionnaire(token: Token, service: ServiceDep) -> QuestionnaireOut:
    """The items in the participant's stored order, and whether it is open."""
    snapshot, response = await run_transaction(service.database, service.questionnaire, token)
    return _out(snapshot, response)


@router.post("/{token}", status_code=201)
async def submit_questionnaire(
    token: Token, body: QuestionnaireIn, service: ServiceDep
) -> QuestionnaireOut:
    """The one submission; every item needs a score on the scale."""
    snapshot, response = await run_transaction(
        service.database, service.submit_questionnaire, token, body.answers
    )
    return _out(snapshot, response)
