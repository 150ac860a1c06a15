"""Bodies of what is noted beside a session: briefings shown, questionnaire exclusions."""

from __future__ import annotations

from datetime import datetime
from typing import Annotated

from pydantic import BaseModel, ConfigDict, Field

from demoshape.web.json_types import Whole
from demoshape.web.schemas import Reason

StepIndex = Annotated[int, Field(strict=True, ge=0, le=1000), Whole]


class _In(BaseModel):
    model_config = ConfigDict(extra="forbid")


class BriefingIn(_In):
    """The step whose briefing the experimenter was shown and acknowledged."""

    step_index: StepIndex


class BriefingOut(BaseModel):
    """A briefing recorded as shown: the block's step, its condition, the text, when."""

    step_index: int
    condition: str
    text: str
    shown_at: datetime


class ExclusionIn(_In):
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
