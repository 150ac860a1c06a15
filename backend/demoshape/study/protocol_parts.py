"""Parts of the study protocol that stand on their own.

Parts of the study protocol that stand on their own: tasks, familiarisation, questionnaire,
the target, the planner and the robot's geometry.

Kept apart from :mod:`demoshape.study.protocol` to keep that module to its size; the price is
one more module to look in. ``Frozen`` is every protocol part's base.
"""

from __future__ import annotations

from typing import Annotated, Any, Literal

from pydantic import (
    BaseModel,
    ConfigDict,
    Field,
    SerializerFunctionWrapHandler,
    model_serializer,
    model_validator,
)

from demoshape.study.schema_rules import exactly_when, together_or_none
from demoshape.study.text import PlainText

MAX_ITEMS = 50
"""The most items a questionnaire may have."""
MAX_INTERVALS = 100
"""The most intervals a feature may have (a block holds at most 100 demonstrations)."""
Metres = Annotated[float, Field(allow_inf_nan=False, ge=-100.0, le=100.0)]
PositiveMetres = Annotated[float, Field(allow_inf_nan=False, gt=0.0, le=100.0)]
Label = Annotated[str, Field(max_length=200), PlainText]
IDENTIFIER_PATTERN = r"^[a-z][a-z0-9_-]{0,39}$"
Identifier = Annotated[str, Field(pattern=IDENTIFIER_PATTERN)]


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
    text: Annotated[str, Field(min_length=1, max_length=500), PlainText]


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
    label: Annotated[str, Field(min_length=1, max_length=200), PlainText]
    direction: Literal[1, -1]


class Target(Frozen):
    """The target distribution: a named kind (over a grid: the kind along both axes, their
    product), or explicit counts per interval (over a grid: per cell, row-major)."""

    model_config = ConfigDict(
        frozen=True,
        extra="forbid",
        json_schema_extra=exactly_when(
            "kind", "counts", ["uniform", "normal", "bimodal"], "counts"
        ),
    )

    kind: Literal["uniform", "normal", "bimodal", "counts"]
    counts: (
        Annotated[list[Annotated[int, Field(ge=0, le=10_000)]], Field(max_length=MAX_INTERVALS)]
        | None
    ) = None

    @model_validator(mode="after")
    def _counts_iff_kind(self) -> Target:
        if (self.kind == "counts") != (self.counts is not None):
            raise ValueError("give counts exactly when kind is 'counts'")
        return self


class PlannerSpec(Frozen):
    """The active condition's planner; ``checksum`` is filled in when the study is created.

    ``exact`` follows the paper's policy (solved once, cached on disk); ``ppo`` a trained model
    file, ``model_path``, which must resolve inside ``DEMOSHAPE_DATA_DIR/models`` (a relative
    path is taken from there; checked where the study is created); ``adaptive`` learns this
    teacher's bias and spread and aims anywhere the robot's travel allows, re-planning at each
    demonstration (fast enough for the request path).
    """

    model_config = ConfigDict(
        frozen=True,
        extra="forbid",
        json_schema_extra=exactly_when("kind", "ppo", ["exact", "adaptive"], "model_path"),
    )

    kind: Literal["exact", "ppo", "adaptive"]
    objective: Literal["deviation", "paper"] = "deviation"
    model_path: Annotated[str, Field(min_length=1, max_length=4096), PlainText] | None = None
    checksum: Annotated[str, Field(pattern=r"^[0-9a-f]{64}$")] | None = None

    @model_validator(mode="after")
    def _model_for_ppo(self) -> PlannerSpec:
        if (self.kind == "ppo") != (self.model_path is not None):
            raise ValueError("give model_path exactly when the planner kind is 'ppo'")
        return self


class Geometry(Frozen):
    """Where the robot stands (x along its forward axis, metres, in the room's frame).

    Natural collection: the robot stays at ``natural_base_x``. Active collection: the target
    landing area is fixed at ``target_area_distance`` from the natural position in the task's
    direction, and the robot asks for interval i by standing so that the area lies at the
    interval's centre from it: base = area - direction * centre_i, clamped to the travel limits.
    Over two features the robot also moves sideways (y, + to its left, which it faces in both
    tasks): the area lies on the natural throw line, y = ``natural_base_y``, and the robot asks
    for lateral interval j by standing at base_y = area_y - centre_j, within the y limits.
    """

    # Both y travel limits or neither; a natural y needs them (the ranges: the validator's).
    model_config = ConfigDict(
        frozen=True,
        extra="forbid",
        json_schema_extra=together_or_none(
            ("travel_min_y", "travel_max_y"), needing=("natural_base_y",)
        ),
    )

    natural_base_x: Metres = 0.0
    target_area_distance: PositiveMetres
    travel_min: Metres
    travel_max: Metres
    natural_base_y: Metres | None = None
    travel_min_y: Metres | None = None
    travel_max_y: Metres | None = None

    @model_validator(mode="after")
    def _limits(self) -> Geometry:
        if not self.travel_min <= self.natural_base_x <= self.travel_max:
            raise ValueError("the natural position must lie within the travel limits")
        if (self.travel_min_y is None) != (self.travel_max_y is None):
            raise ValueError("give both y travel limits or neither")
        if self.travel_min_y is None or self.travel_max_y is None:
            if self.natural_base_y is not None:
                raise ValueError("a natural y position needs the y travel limits")
        elif not self.travel_min_y <= self.base_y <= self.travel_max_y:
            raise ValueError("the natural y position must lie within the y travel limits")
        return self

    @model_serializer(mode="wrap")
    def _without_unset_y(self, handler: SerializerFunctionWrapHandler) -> dict[str, Any]:
        # A y travel limit of 0 is a limit (it stays); a natural y of 0 is the default one.
        dumped = drop_unset(handler(self), ("travel_min_y", "travel_max_y"))
        return drop_unset(dumped, ("natural_base_y",), unset=(None, 0.0))

    @property
    def base_y(self) -> float:
        """The robot's natural y position (0 when the geometry has no y travel)."""
        return 0.0 if self.natural_base_y is None else self.natural_base_y

    def y_limits(self) -> tuple[float, float] | None:
        """The robot's y travel limits, if it moves sideways (a protocol over two features)."""
        if self.travel_min_y is None or self.travel_max_y is None:
            return None
        return self.travel_min_y, self.travel_max_y

    def target_area_x(self, direction: int) -> float:
        """The target landing area's position for a task thrown in ``direction``."""
        return self.natural_base_x + direction * self.target_area_distance
