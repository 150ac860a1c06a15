"""What is noted beside a session: briefings shown and questionnaire exclusions.

Neither changes the session's state, so neither takes ``If-Match`` nor advances the session's
version, and neither gates a throw.
"""

from __future__ import annotations

from datetime import datetime
from typing import Annotated

from fastapi import APIRouter, Response
from pydantic import BaseModel, Field

from demoshape.services import briefings, questionnaire_exclusions
from demoshape.services.questionnaire_exclusions import ExclusionState
from demoshape.services.transactions import run_transaction
from demoshape.web.deps import Actor, ContextDep, Experimenter
from demoshape.web.json_types import Whole
from demoshape.web.request_body import RequestBody
from demoshape.web.routes.ids import ParticipantId
from demoshape.web.routing import ApiRoute
from demoshape.web.schemas import Reason

StepIndex = Annotated[int, Field(strict=True, ge=0, le=1000), Whole]


class BriefingIn(RequestBody):
    """The step whose briefing the experimenter was shown and acknowledged."""

    step_index: StepIndex


class BriefingOut(BaseModel):
    """A briefing recorded as shown: the block's step, its condition, the text, when."""

    step_index: int
    condition: str
    text: str
    shown_at: datetime


class ExclusionIn(RequestBody):
    """Why a questionnaire answer is excluded from the analysis, or included again."""

    reason: Reason


class ExclusionDecisionOut(BaseModel):
    """One decision on a questionnaire answer: excluded, or included again."""

    excluded: bool
    reason: str
    decided_by: str
    decided_at: datetime


class ExclusionOut(BaseModel):
    """Whether the participant's questionnaire answer is left out of the analysis now, and
    every decision on it, oldest first."""

    participant_id: int
    excluded: bool
    decisions: list[ExclusionDecisionOut]


router = APIRouter(
    prefix="/api/participants", tags=["sessions"], dependencies=[Experimenter], route_class=ApiRoute
)


def _briefing_out(shown: briefings.Shown) -> BriefingOut:
    return BriefingOut(
        step_index=shown.step_index,
        condition=shown.condition,
        text=shown.text,
        shown_at=shown.shown_at,
    )


def _exclusion_out(state: ExclusionState) -> ExclusionOut:
    return ExclusionOut(
        participant_id=state.participant_id,
        excluded=state.excluded,
        decisions=[
            ExclusionDecisionOut(
                excluded=d.excluded,
                reason=d.reason,
                decided_by=d.decided_by,
                decided_at=d.decided_at,
            )
            for d in state.decisions
        ],
    )


@router.get("/{participant_id}/briefings")
async def list_briefings(participant_id: ParticipantId, context: ContextDep) -> list[BriefingOut]:
    """The briefings recorded as shown to the participant's experimenter, by step."""
    shown = await run_transaction(context, briefings.shown, participant_id)
    return [_briefing_out(s) for s in shown]


@router.post("/{participant_id}/briefings", status_code=201)
async def record_briefing(
    participant_id: ParticipantId, body: BriefingIn, context: ContextDep, response: Response
) -> BriefingOut:
    """Record that the briefing of the block at ``step_index`` was shown and acknowledged.

    The step must be one of the participant's blocks whose condition has a briefing in the
    protocol (else 422). Recording it again stores nothing and answers with the first record
    (header ``Idempotent-Replayed: true``). The session's version is left alone, and throws
    are accepted with or without it.
    """
    shown = await run_transaction(context, briefings.record, participant_id, body.step_index)
    if shown.replayed:
        response.headers["Idempotent-Replayed"] = "true"
    return _briefing_out(shown)


@router.get("/{participant_id}/questionnaire/exclusion")
async def get_exclusion(participant_id: ParticipantId, context: ContextDep) -> ExclusionOut:
    """Whether the participant's questionnaire answer is excluded from the analysis."""
    state = await run_transaction(context, questionnaire_exclusions.state, participant_id)
    return _exclusion_out(state)


@router.post("/{participant_id}/questionnaire/exclusion", status_code=201)
async def exclude_answer(
    participant_id: ParticipantId, body: ExclusionIn, context: ContextDep, actor: Actor
) -> ExclusionOut:
    """Exclude the participant's questionnaire answer from the analysis, with a reason.

    The answer stays stored and exported with every decision on it. 409 when the participant
    has not answered, or the answer is already excluded.
    """
    state = await run_transaction(
        context, questionnaire_exclusions.exclude, participant_id, body.reason, actor
    )
    return _exclusion_out(state)


@router.delete("/{participant_id}/questionnaire/exclusion")
async def include_answer(
    participant_id: ParticipantId, body: ExclusionIn, context: ContextDep, actor: Actor
) -> ExclusionOut:
    """Count an excluded questionnaire answer in the analysis again, with a reason.

    The exclusion is not deleted: the undoing is recorded beside it. 409 when the answer is
    not excluded.
    """
    state = await run_transaction(
        context, questionnaire_exclusions.include, participant_id, body.reason, actor
    )
    return _exclusion_out(state)
