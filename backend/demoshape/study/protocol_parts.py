"""Parts of the study protocol that stand on their own: tasks, familiarisation, questionnaire.

Kept apart from :mod:`demoshape.study.protocol` to keep that module to its size; the price is
one more module to look in. ``Frozen`` is every protocol part's base.
"""

from __future__ import annotations

from typing import Annotated, Any, Literal

from pydantic import BaseModel, ConfigDict, Field, model_validator

from demoshape.study.text import NoNul

MAX_ITEMS = 50
"""The most items a questionnaire may have."""
Label = Annotated[str, Field(max_length=200), NoNul]
Identifier = Annotated[str, Field(pattern=r"^[a-z][a-z0-9_-]{0,39}$")]


class Frozen(BaseModel):
    """A protocol part: immutable, no unknown fields."""

    model_config = ConfigDict(frozen=True, extra="forbid")


def drop_unset(
    dumped: dict[str, Any], names: tuple[str, ...], unset: tuple[Any, ...] = (None, {})
) -> dict[str, Any]:
    """``dumped`` without the optional ``names`` that are unset (one of ``unset``: null, or an
    empty mapping), so that a protocol stored before they existed keeps its canonical JSON
    and its checksum."""
    for name in names:
        if name in dumped and any(dumped[name] == value for value in unset):
            dumped.pop(name)
    return dumped


class Familiarisation(Frozen):
    """Practice before each task's first block: ends after a run of valid throws or a time."""

    consecutive_valid: Annotated[int, Field(ge=1, le=100)] = 3
    time_limit_s: Annotated[float, Field(allow_inf_nan=False, gt=0, le=86_400)] = 300.0


class LikertItem(Frozen):
    """One questionnaire item."""

    id: Identifier
    text: Annotated[str, Field(min_length=1, max_length=500), NoNul]


class Questionnaire(Frozen):
    """Likert items given after the ``after_condition``-th condition, in a random order."""

    items: Annotated[list[LikertItem], Field(min_length=1, max_length=MAX_ITEMS)]
    scale_min: Literal[1] = 1
    scale_max: Annotated[int, Field(ge=2, le=10)] = 5
    low_label: Label = "not important at all"
    high_label: Label = "extremely important"
    after_condition: Annotated[int, Field(ge=1, le=10)] = 1

    @model_validator(mode="after")
    def _unique_items(self) -> Questionnaire:
        ids = [item.id for item in self.items]
        if len(set(ids)) != len(ids):
            raise ValueError("questionnaire item ids must be unique")
        return self


class Task(Frozen):
    """A task; ``direction`` is +1 when the ball flies along the robot's x axis, -1 against."""

    id: Identifier
    label: Annotated[str, Field(min_length=1, max_length=200), NoNul]
    direction: Literal[1, -1]
