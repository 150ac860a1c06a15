"""The participant's questionnaire, opened by the token in their link (and nothing else)."""

from __future__ import annotations

from typing import Annotated

from fastapi import APIRouter, Path

from demoshape.services import questionnaire
from demoshape.services.transactions import run_transaction
from demoshape.study.session import State
from demoshape.study.shapes import AnswersRecord
from demoshape.study.snapshot import SessionSnapshot
from demoshape.web.deps import ContextDep
from demoshape.web.routing import ApiRoute
from demoshape.web.schemas import LikertItemOut, QuestionnaireIn, QuestionnaireOut

router = APIRouter(prefix="/api/questionnaire", tags=["questionnaire"], route_class=ApiRoute)

Token = Annotated[str, Path(min_length=8, max_length=64, pattern=r"^[A-Za-z0-9_-]+$")]


def _out(snapshot: SessionSnapshot, response: AnswersRecord | None) -> QuestionnaireOut:
    # A link may be shared or left open on a device: once submitted it exposes nothing.
    form = snapshot.view.protocol.questionnaire
    if response is not None:
        return QuestionnaireOut(
            participant_code=None,
            items=[],
            scale_min=1 if form is None else form.scale_min,
            scale_max=5 if form is None else form.scale_max,
            low_label="",
            high_label="",
            open=False,
            submitted=True,
            answers=None,
        )
    items = {} if form is None else {i.id: i.text for i in form.items}
    return QuestionnaireOut(
        participant_code=snapshot.participant.code,
        items=[
            LikertItemOut(id=i, text=items[i]) for i in snapshot.participant.questionnaire_order
        ],
        scale_min=1 if form is None else form.scale_min,
        scale_max=5 if form is None else form.scale_max,
        low_label="" if form is None else form.low_label,
        high_label="" if form is None else form.high_label,
        open=snapshot.view.state is State.QUESTIONNAIRE,
        submitted=False,
        answers=None,
    )


@router.get("/{token}")
async def get_questionnaire(token: Token, context: ContextDep) -> QuestionnaireOut:
    """The items in the participant's stored order, and whether it is open; once
    submitted, only that it was."""
    snapshot, response = await run_transaction(context, questionnaire.questionnaire, token)
    return _out(snapshot, response)


@router.post("/{token}", status_code=201)
async def submit_questionnaire(
    token: Token, body: QuestionnaireIn, context: ContextDep
) -> QuestionnaireOut:
    """The one submission; every item needs a score on the scale. The answer says only
    that it was submitted; a second submission is refused (409)."""
    snapshot, response = await run_transaction(
        context, questionnaire.submit_questionnaire, token, body.answers
    )
    return _out(snapshot, response)
