"""The study protocol: a frozen, versioned, checksummed description of the whole study.

Optional fields added after studies were stored (``briefings``, the second feature
``lateral``, the geometry's y travel) are left out of every dump while unset, so a stored
protocol without them keeps its canonical JSON and its checksum; the price is that a dump does
not list every field the schema knows.

A protocol bins one feature (the landing distance along the throw, as the paper) or two: with
``lateral`` the lateral offset from the throw line as well, over a grid of N1 x N2 cells
(:mod:`demoshape.core.grid`, row-major); its counts, target and planner are then over the
cells, and the robot asks for a cell by where it stands in x and y.
"""

from __future__ import annotations

import hashlib
import json
from functools import lru_cache
from typing import Annotated, Any, Literal

import numpy as np
from pydantic import (
    ConfigDict,
    Field,
    SerializerFunctionWrapHandler,
    ValidationInfo,
    field_validator,
    model_serializer,
    model_validator,
)

from demoshape.core import grid, targets
from demoshape.core.binning import Binning, OutsideRule
from demoshape.core.grid import GridBinning
from demoshape.planning.problem import CollectionProblem
from demoshape.study.protocol_parts import (
    MAX_INTERVALS,
    Familiarisation,
    Frozen,
    Geometry,
    Identifier,
    LikertItem,
    Metres,
    PlannerSpec,
    PositiveMetres,
    Questionnaire,
    Target,
    Task,
    drop_unset,
)
from demoshape.study.text import PlainText

SCHEMA_VERSION: Literal["demoshape-protocol/1"] = "demoshape-protocol/1"

Condition = Literal["natural", "active"]
MAX_BRIEFING = 2000
"""The most characters of a condition's briefing."""
Briefing = Annotated[str, Field(min_length=1, max_length=MAX_BRIEFING), PlainText]


class Feature(Frozen):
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


class LateralFeature(Feature):
    """The second binned feature: the landing's lateral offset from the throw line, metres,
    + to the robot's left; ``plausible_max`` bounds its magnitude. ``sigma_d`` is the teacher
    model's spread along it (interval units; default: the protocol's ``sigma_d``)."""

    name: Identifier = "lateral_offset"
    low: Metres
    sigma_d: Annotated[float, Field(allow_inf_nan=False, gt=0, le=100)] | None = None

    @model_validator(mode="after")
    def _symmetric_plausibility(self) -> LateralFeature:
        if self.plausible_max < -self.low:
            raise ValueError("plausible_max must not be below the valid range's magnitude")
        return self


# Over two features (``lateral`` given) the geometry has its y limits and the planner is not
# the adaptive one; the rest of the validator's rules are over values JSON Schema cannot relate.
_TWO_FEATURES_RULE = {
    "allOf": [
        {
            "if": {"required": ["lateral"], "properties": {"lateral": {"type": "object"}}},
            "then": {
                "properties": {
                    "geometry": {"required": ["travel_min_y", "travel_max_y"]},
                    "planner": {"properties": {"kind": {"enum": ["exact", "ppo"]}}},
                }
            },
        }
    ]
}


def _protocol_schema(schema: dict[str, Any]) -> None:
    """The protocol's JSON Schema: its rule over two features, and the paper's as an example."""
    schema.update(_TWO_FEATURES_RULE)
    schema["examples"] = [paper_ballthrow().model_dump(mode="json")]


class Protocol(Frozen):
    """Everything a study fixes before its first participant (paper §IV-B)."""

    schema_version: Literal["demoshape-protocol/1"] = SCHEMA_VERSION
    name: Annotated[str, Field(min_length=1, max_length=200), PlainText]
    model_config = ConfigDict(
        frozen=True,
        extra="forbid",
        json_schema_extra=_protocol_schema,
    )

    tasks: Annotated[list[Task], Field(min_length=1, max_length=10)]
    conditions: Annotated[
        list[Condition], Field(min_length=1, max_length=2, json_schema_extra={"uniqueItems": True})
    ]
    demonstrations_per_block: Annotated[int, Field(ge=1, le=100)]
    feature: Feature
    lateral: LateralFeature | None = None
    """The second binned feature, if the protocol bins two (a grid of cells)."""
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
        if self.lateral is not None:
            if self.geometry.y_limits() is None:
                raise ValueError("a protocol over two features needs the geometry's y limits")
            if self.planner.kind == "adaptive":
                raise ValueError("the adaptive planner works along one feature, not a grid")
            if self.n_cells > MAX_INTERVALS:
                raise ValueError(f"a grid may have at most {MAX_INTERVALS} cells")
        counts = self.target_counts()
        if len(counts) != self.n_cells:
            raise ValueError(f"the target needs {self.n_cells} counts")
        if sum(counts) != self.demonstrations_per_block:
            raise ValueError("the target counts must sum to demonstrations_per_block")
        return self

    @model_serializer(mode="wrap")
    def _without_unset_briefings(self, handler: SerializerFunctionWrapHandler) -> dict[str, Any]:
        return drop_unset(handler(self), ("briefings", "lateral"))

    def briefing(self, condition: str | None) -> str | None:
        """The briefing given before each block of ``condition``, if the protocol has one."""
        briefings = self.briefings or {}
        return next((text for key, text in briefings.items() if key == condition), None)

    def binning(self) -> Binning:
        """The feature's intervals; values outside the valid range are invalid throws."""
        feature = self.feature
        return _binning(feature.low, feature.high, feature.interval, feature.tolerance)

    def grid_binning(self) -> GridBinning | None:
        """The grid of the two features' intervals (``None``: the protocol bins one)."""
        lateral = self.lateral
        if lateral is None:
            return None
        second = _binning(lateral.low, lateral.high, lateral.interval, lateral.tolerance)
        return GridBinning(self.binning(), second)

    @property
    def n_cells(self) -> int:
        """How many intervals (over two features: cells) a block's counts have."""
        first = self.binning().n_bins
        lateral = self.grid_binning()
        return first if lateral is None else lateral.n_cells

    def target_counts(self) -> tuple[int, ...]:
        """n_targ: the target number of demonstrations per interval (or cell) in one block."""
        if self.target.counts is not None:
            return tuple(self.target.counts)
        cells = self.grid_binning()
        horizon = self.demonstrations_per_block
        if cells is not None:
            counts = grid.target_counts(self.target.kind, cells.shape, horizon)
        else:
            probabilities = targets.named(self.target.kind, self.binning().n_bins)
            counts = targets.largest_remainder(list(probabilities), horizon)
        return tuple(int(c) for c in np.asarray(counts))

    def problem(self) -> CollectionProblem:
        """The active-collection MDP this protocol's planner solves (over a grid's cells)."""
        cells = self.grid_binning()
        if cells is None or self.lateral is None:
            return CollectionProblem(self.target_counts(), self.sigma_d)
        second = self.lateral.sigma_d
        return CollectionProblem(self.target_counts(), self.sigma_d, cells.shape, second)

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


def paper_ballthrow_2d() -> Protocol:
    """The paper's protocol over two features (its §VI future work): 3 landing-distance
    intervals of 0.4 m over [0.3, 1.5] m x 3 lateral intervals of 0.2 m centred on the throw
    line, 18 demonstrations a block (2 per cell), the exact planner over the 9 cells."""
    body = paper_ballthrow().model_dump(mode="json")
    body["name"] = "Shaping two features at once: forward and backward ball-throwing"
    body["demonstrations_per_block"] = 18
    body["feature"] |= {"interval": 0.4}
    body["lateral"] = {
        "low": -0.3,
        "high": 0.3,
        "interval": 0.2,
        "plausible_max": 10.0,
        "tolerance": 0.025,
    }
    body["geometry"] |= {"natural_base_y": 0.0, "travel_min_y": -0.5, "travel_max_y": 0.5}
    return Protocol.model_validate(body)


PRESETS = {
    "paper-ballthrow": paper_ballthrow,
    "paper-ballthrow-adaptive": paper_ballthrow_adaptive,
    "paper-ballthrow-2d": paper_ballthrow_2d,
}
