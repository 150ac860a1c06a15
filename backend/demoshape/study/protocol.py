"""The study protocol: a frozen, versioned, checksummed description of the whole study.

Optional fields added after studies were stored (``briefings``) are left out of every dump
while unset, so a stored protocol without them keeps its canonical JSON and its checksum; the
price is that a dump does not list every field the schema knows.
"""

from __future__ import annotations

import hashlib
import json
from functools import lru_cache
from typing import Annotated, Any, Literal

import numpy as np
from pydantic import (
    BaseModel,
    ConfigDict,
    Field,
    SerializerFunctionWrapHandler,
    ValidationInfo,
    field_validator,
    model_serializer,
    model_validator,
)

from demoshape.core import targets
from demoshape.core.binning import Binning, OutsideRule
from demoshape.planning.problem import CollectionProblem
from demoshape.study.text import NoNul

SCHEMA_VERSION: Literal["demoshape-protocol/1"] = "demoshape-protocol/1"

Metres = Annotated[float, Field(allow_inf_nan=False, ge=-100.0, le=100.0)]
PositiveMetres = Annotated[float, Field(allow_inf_nan=False, gt=0.0, le=100.0)]
Identifier = Annotated[str, Field(pattern=r"^[a-z][a-z0-9_-]{0,39}$")]
Condition = Literal["natural", "active"]
MAX_INTERVALS = 100
"""The most intervals a feature may have (a block holds at most 100 demonstrations)."""
MAX_ITEMS = 50
"""The most items a questionnaire may have."""
Label = Annotated[str, Field(max_length=200), NoNul]
MAX_BRIEFING = 2000
"""The most characters of a condition's briefing."""
Briefing = Annotated[str, Field(min_length=1, max_length=MAX_BRIEFING), NoNul]


class _Frozen(BaseModel):
    model_config = ConfigDict(frozen=True, extra="forbid")


class Task(_Frozen):
    """A task; ``direction`` is +1 when the ball flies along the robot's x axis, -1 against."""

    id: Identifier
    label: Annotated[str, Field(min_length=1, max_length=200), NoNul]
    direction: Literal[1, -1]


class Feature(_Frozen):
    """The binned feature: its valid range, interval length and the largest plausible value.

    ``tolerance`` widens the valid range on both sides: a throw that lands within it of an edge
    counts in the edge interval (the paper's data count a ball that touches the boundary line).
    """

    name: Identifier = "landing_distance"
    unit: Literal["m"] = "m"
    low: Annotated[float, Field(allow_inf_nan=False, ge=0.0, le=100.0)]
    high: PositiveMetres
    interval: PositiveMetres
    plausible_max: PositiveMetres
    tolerance: Annotated[float, Field(allow_inf_nan=False, ge=0.0, le=1.0)] = 0.0

    @field_validator("interval")
    @classmethod
    def _few_intervals(cls, interval: float, info: ValidationInfo) -> float:
        # Counted before anything is built: a tiny interval would allocate millions of edges.
        low, high = info.data.get("low"), info.data.get("high")
        if low is not None and high is not None and (high - low) > interval * (MAX_INTERVALS + 0.5):
            raise ValueError(f"the valid range holds more than {MAX_INTERVALS} such intervals")
        return interval

    @model_validator(mode="after")
    def _consistent(self) -> Feature:
        Binning(self.low, self.high, self.interval)
        if self.plausible_max < self.high:
            raise ValueError("plausible_max must not be below the valid range's top")
        return self


class Target(_Frozen):
    """The target distribution: a named kind, or explicit counts per interval."""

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


class PlannerSpec(_Frozen):
    """The active condition's planner; ``checksum`` is filled in when the study is created.

    ``exact`` follows the paper's policy (solved once, cached on disk); ``ppo`` a trained model
    file, ``model_path``, which must resolve inside ``DEMOSHAPE_DATA_DIR/models`` (a relative
    path is taken from there; checked where the study is created); ``adaptive`` learns this
    teacher's bias and spread and aims anywhere the robot's travel allows, re-planning at each
    demonstration (fast enough for the request path).
    """

    kind: Literal["exact", "ppo", "adaptive"]
    objective: Literal["deviation", "paper"] = "deviation"
    model_path: Annotated[str, Field(min_length=1, max_length=4096), NoNul] | None = None
    checksum: Annotated[str, Field(pattern=r"^[0-9a-f]{64}$")] | None = None

    @model_validator(mode="after")
    def _model_for_ppo(self) -> PlannerSpec:
        if (self.kind == "ppo") != (self.model_path is not None):
            raise ValueError("give model_path exactly when the planner kind is 'ppo'")
        return self


class Geometry(_Frozen):
    """Where the robot stands (x along its forward axis, metres, in the room's frame).

    Natural collection: the robot stays at ``natural_base_x``. Active collection: the target
    landing area is fixed at ``target_area_distance`` from the natural position in the task's
    direction, and the robot asks for interval i by standing so that the area lies at the
    interval's centre from it: base = area - direction * centre_i, clamped to the travel limits.
    """

    natural_base_x: Metres = 0.0
    target_area_distance: PositiveMetres
    travel_min: Metres
    travel_max: Metres

    @model_validator(mode="after")
    def _limits(self) -> Geometry:
        if not self.travel_min <= self.natural_base_x <= self.travel_max:
            raise ValueError("the natural position must lie within the travel limits")
        return self

    def target_area_x(self, direction: int) -> float:
        """The target landing area's position for a task thrown in ``direction``."""
        return self.natural_base_x + direction * self.target_area_distance


class Familiarisation(_Frozen):
    """Practice before each task's first block: ends after a run of valid throws or a time."""

    consecutive_valid: Annotated[int, Field(ge=1, le=100)] = 3
    time_limit_s: Annotated[float, Field(allow_inf_nan=False, gt=0, le=86_400)] = 300.0


class LikertItem(_Frozen):
    """One questionnaire item."""

    id: Identifier
    text: Annotated[str, Field(min_length=1, max_length=500), NoNul]


class Questionnaire(_Frozen):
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


class Protocol(_Frozen):
    """Everything a study fixes before its first participant (paper §IV-B)."""

    schema_version: Literal["demoshape-protocol/1"] = SCHEMA_VERSION
    name: Annotated[str, Field(min_length=1, max_length=200), NoNul]
    tasks: Annotated[list[Task], Field(min_length=1, max_length=10)]
    conditions: Annotated[list[Condition], Field(min_length=1, max_length=2)]
    demonstrations_per_block: Annotated[int, Field(ge=1, le=100)]
    feature: Feature
    target: Target
    sigma_d: Annotated[float, Field(allow_inf_nan=False, gt=0, le=100)]
    planner: PlannerSpec
    geometry: Geometry
    familiarisation: Familiarisation
    questionnaire: Questionnaire | None
    briefings: Annotated[dict[Condition, Briefing], Field(max_length=2)] | None = None
    """What the participant is told before each block of a condition (paper §IV-B.5)."""

    @model_validator(mode="after")
    def _consistent(self) -> Protocol:
        if len(set(self.conditions)) != len(self.conditions):
            raise ValueError("conditions must be unique")
        if self.briefings and not set(self.briefings) <= set(self.conditions):
            raise ValueError("a briefing is given for a condition the protocol does not have")
        if len({task.id for task in self.tasks}) != len(self.tasks):
            raise ValueError("task ids must be unique")
        if self.questionnaire and self.questionnaire.after_condition > len(self.conditions):
            raise ValueError("the questionnaire comes after a condition that does not exist")
        counts = self.target_counts()
        if len(counts) != self.binning().n_bins:
            raise ValueError(f"the target needs {self.binning().n_bins} counts")
        if sum(counts) != self.demonstrations_per_block:
            raise ValueError("the target counts must sum to demonstrations_per_block")
        return self

    @model_serializer(mode="wrap")
    def _without_unset_briefings(self, handler: SerializerFunctionWrapHandler) -> dict[str, Any]:
        dumped: dict[str, Any] = handler(self)
        if not dumped.get("briefings"):
            dumped.pop("briefings", None)
        return dumped

    def briefing(self, condition: str | None) -> str | None:
        """The briefing given before each block of ``condition``, if the protocol has one."""
        briefings = self.briefings or {}
        return next((text for key, text in briefings.items() if key == condition), None)

    def binning(self) -> Binning:
        """The feature's intervals; values outside the valid range are invalid throws."""
        feature = self.feature
        return _binning(feature.low, feature.high, feature.interval, feature.tolerance)

    def target_counts(self) -> tuple[int, ...]:
        """n_targ: the target number of demonstrations per interval in one block."""
        if self.target.counts is not None:
            return tuple(self.target.counts)
        n_bins = self.binning().n_bins
        probabilities = targets.named(self.target.kind, n_bins)
        counts = targets.largest_remainder(list(probabilities), self.demonstrations_per_block)
        return tuple(int(c) for c in np.asarray(counts))

    def problem(self) -> CollectionProblem:
        """The active-collection MDP this protocol's planner solves."""
        return CollectionProblem(self.target_counts(), self.sigma_d)

    def canonical_json(self) -> str:
        """The protocol as canonical JSON (sorted keys, no spaces), the input of its checksum."""
        return json.dumps(self.model_dump(mode="json"), sort_keys=True, separators=(",", ":"))

    def checksum(self) -> str:
        """sha256 of the canonical JSON."""
        return hashlib.sha256(self.canonical_json().encode()).hexdigest()


@lru_cache(maxsize=64)
def _binning(low: float, high: float, width: float, tolerance: float) -> Binning:
    # Binning is frozen and checks itself when built: every request asks for it several times.
    return Binning(low, high, width, OutsideRule.ERROR, tolerance)


PAPER_ACTIVE_BRIEFING = (
    "In this block the robot's base may move after each of your throws. Throw from where the "
    "robot stands each time, aiming at the target landing area as before."
)
"""What the paper's participants were told before active collection (§IV-B.5)."""


def paper_ballthrow() -> Protocol:
    """The paper's protocol (§IV-B): two ball-throwing tasks, natural vs active, 12 each,
    with the paper's briefing before each active block."""
    return Protocol(
        name="Shaping imbalance into balance: forward and backward ball-throwing",
        tasks=[
            Task(id="forward", label="Forward ball-throwing", direction=1),
            Task(id="backward", label="Backward ball-throwing", direction=-1),
        ],
        conditions=["natural", "active"],
        demonstrations_per_block=12,
        # The ball's radius: its published data count a throw 2 cm short of the area (§V-B.1).
        feature=Feature(low=0.3, high=1.5, interval=0.2, plausible_max=10.0, tolerance=0.025),
        target=Target(kind="uniform"),
        sigma_d=0.5,
        planner=PlannerSpec(kind="exact", objective="deviation"),
        geometry=Geometry(
            natural_base_x=0.0, target_area_distance=0.9, travel_min=-0.5, travel_max=0.5
        ),
        familiarisation=Familiarisation(consecutive_valid=3, time_limit_s=300.0),
        questionnaire=Questionnaire(
            items=[
                LikertItem(
                    id="landing_distance_diversity",
                    text="How important is the diversity of landing distances in the "
                    "demonstrations for the robot to master ball-throwing?",
                ),
                LikertItem(
                    id="arm_average_velocity",
                    text="How important is the robot arm's average velocity in the "
                    "demonstrations for the robot to master ball-throwing?",
                ),
                LikertItem(
                    id="hand_final_position",
                    text="How important is the robot hand's final stopping position in the "
                    "demonstrations for the robot to master ball-throwing?",
                ),
            ],
            after_condition=1,
        ),
        briefings={"active": PAPER_ACTIVE_BRIEFING},
    )


def paper_ballthrow_adaptive() -> Protocol:
    """The paper's protocol with the adaptive planner in the active condition."""
    protocol = paper_ballthrow()
    return protocol.model_copy(
        update={
            "name": protocol.name + " (adaptive planner)",
            "planner": PlannerSpec(kind="adaptive", objective="deviation"),
        }
    )


PRESETS = {"paper-ballthrow": paper_ballthrow, "paper-ballthrow-adaptive": paper_ballthrow_adaptive}
