"""Request and response bodies of the API."""

from __future__ import annotations

from datetime import datetime
from typing import Annotated, Literal

from pydantic import BaseModel, ConfigDict, Field, WithJsonSchema, model_validator

from demoshape.core.trajectory import TRAJECTORY_SHAPE
from demoshape.study.protocol import Condition
from demoshape.study.protocol_parts import IDENTIFIER_PATTERN, MAX_ITEMS, Identifier
from demoshape.study.records import MovedBy
from demoshape.study.schema_rules import together_or_none
from demoshape.study.text import NOT_BLANK, PlainText
from demoshape.web.json_types import Whole, inline_enum
from demoshape.web.request_body import RequestBody
from demoshape.web.robot_schemas import MovedByOut, RecordingLostOut, RobotOut
from demoshape.web.study_schemas import PlannerStatusOut

# Wide sanity bounds; the protocol's plausible range is checked by the study domain.
Distance = Annotated[float, Field(strict=True, allow_inf_nan=False, ge=0.0, le=1000.0)]
Position = Annotated[float, Field(strict=True, allow_inf_nan=False, ge=-1000.0, le=1000.0)]
TrajectoryValue = Annotated[float, Field(strict=True, allow_inf_nan=False, ge=-1e6, le=1e6)]
_SAMPLES, _VALUES = TRAJECTORY_SHAPE
TrajectoryRow = Annotated[list[TrajectoryValue], Field(min_length=_VALUES, max_length=_VALUES)]
Trajectory30 = Annotated[list[TrajectoryRow], Field(min_length=_SAMPLES, max_length=_SAMPLES)]
Note = Annotated[str, Field(strict=True, min_length=1, max_length=1000), PlainText]
# The services refuse a reason that is all spaces (each with a message of its own).
Reason = Annotated[
    str,
    Field(strict=True, min_length=1, max_length=1000, json_schema_extra={"pattern": NOT_BLANK}),
    PlainText,
]
ShortText = Annotated[str, Field(strict=True, min_length=1, max_length=40), PlainText]


_UNIQUE = {"uniqueItems": True}


class DemographicsIn(RequestBody):
    """Optional demographics, stored apart from the session data."""

    age_bracket: ShortText | None = None
    gender: ShortText | None = None
    coding_experience: ShortText | None = None
    ball_throwing_experience: ShortText | None = None


class ParticipantIn(RequestBody):
    """Enrolment; orders given by hand override counterbalancing and need a reason: the
    condition and task orders are each the protocol's conditions and task ids, each once."""

    model_config = ConfigDict(
        json_schema_extra=together_or_none(("condition_order", "task_order", "override_reason")),
    )

    condition_order: (
        Annotated[list[Condition], Field(min_length=1, max_length=2, json_schema_extra=_UNIQUE)]
        | None
    ) = None
    task_order: (
        Annotated[list[Identifier], Field(min_length=1, max_length=10, json_schema_extra=_UNIQUE)]
        | None
    ) = None
    override_reason: Reason | None = None
    demographics: DemographicsIn | None = None

    @model_validator(mode="after")
    def _override_complete(self) -> ParticipantIn:
        given = (self.condition_order is not None, self.task_order is not None)
        if any(given) and not all(given):
            raise ValueError("an override gives both condition_order and task_order")
        if all(given) and self.override_reason is None:
            raise ValueError("an order override needs an override_reason")
        if not any(given) and self.override_reason is not None:
            raise ValueError("override_reason without an override")
        return self


class ParticipantOut(BaseModel):
    """A participant (pseudonymous) with their orders and questionnaire link."""

    id: int
    study_id: int
    ordinal: int
    code: str
    condition_order: list[str]
    task_order: list[str]
    override_reason: str | None
    questionnaire_order: list[str]
    questionnaire_url: str
    questionnaire_token: str = Field(
        description="The token of questionnaire_url, for /api/questionnaire/{token}."
    )
    enrolled_at: datetime
    state: str


class TrajectoryIn(RequestBody):
    """The paper's 30 x 6 joint values and 30 x 6 hand poses of a throw."""

    joints: Trajectory30
    hand_poses: Trajectory30


class DemonstrationIn(RequestBody):
    """One throw: the landing distance from the robot (``null``: missed, not measured)."""

    landing_distance_m: Distance | None
    robot_base_position_m: Position | None = None
    trajectory: TrajectoryIn | None = None
    lateral_offset_m: Position | None = Field(
        default=None,
        description="A protocol over two features: the landing's offset from the throw line "
        "(+ to the robot's left); required with a landing distance, refused otherwise.",
    )
    robot_base_position_y_m: Position | None = Field(
        default=None,
        description="A protocol over two features: where the robot stood sideways, when not "
        "where instructed.",
    )


class SubmissionIn(DemonstrationIn):
    """A throw to store; naming a refused entry re-enters it (it is closed with the throw)."""

    resolves_refused_entry_id: (
        Annotated[int, Field(strict=True, ge=1, le=2**31 - 1), Whole] | None
    ) = Field(
        default=None,
        description="The participant's open refused entry this throw re-enters.",
    )
    robot_moved_by: Annotated[str, inline_enum(MovedBy, MovedBy.MANUAL)] | None = Field(
        default=None,
        description="``manual``: the experimenter moved the robot by hand (stored with the throw).",
    )


class CorrectionIn(RequestBody):
    """Void a demonstration with a reason, optionally re-entering it."""

    reason: Reason
    re_enter: DemonstrationIn | None = None


class ReasonIn(RequestBody):
    """An optional reason for a session step."""

    reason: Note | None = None


class DecisionOut(BaseModel):
    """The planner's decision in effect for a demonstration."""

    counts_before: list[int] | None
    target_interval: int | None
    target_cell: tuple[int, int] | None = Field(
        default=None,
        description="Over two features: the cell asked for as its (distance, lateral) "
        "intervals; `target_interval` is then the cell, row-major.",
    )
    robot_to_target_m: float | None
    base_offset_m: float | None
    planner_name: str | None
    planner_checksum: str | None
    planner_belief: dict[str, float] | None = Field(
        default=None,
        description="What the adaptive planner believed about the teacher when it decided: "
        "bias and spread (mean, sd) in interval units, and the throws it had seen.",
    )


class DemonstrationOut(BaseModel):
    """A stored demonstration."""

    id: int
    participant_id: int
    phase: str
    task: str
    condition: str | None
    step_index: int
    attempt: int
    landing_distance_m: float | None
    valid: bool
    interval: int | None
    robot_base_position_m: float
    robot_moved_by: MovedByOut
    recording_lost: RecordingLostOut | None = Field(
        default=None,
        description="Why the throw has no trajectory although a kinesthetic recording for it "
        "was under way: ``connection`` (the robot's connection was lost), ``detached`` (the "
        "robot was detached or replaced), ``taken_over`` (another session took the robot "
        "over), ``restarted`` (the server was restarted before the throw was stored); null "
        "when nothing was lost.",
    )
    re_entered_from_step_index: int | None = Field(
        default=None,
        description="The step (its index) the refused entry this throw re-entered was typed "
        "under, when the throw was stored in another step (``step_index``); null otherwise.",
    )
    lateral_offset_m: float | None = Field(
        default=None, description="Over two features: the landing's offset (+ robot's left)."
    )
    robot_base_position_y_m: float | None = Field(
        default=None, description="Over two features: where the robot stood sideways."
    )
    decision: DecisionOut
    has_trajectory: bool
    created_at: datetime
    voided_at: datetime | None
    void_reason: str | None
    replaces_id: int | None


class FamiliarisationOut(BaseModel):
    """Familiarisation progress against its rule."""

    throws: int
    consecutive_valid: int
    needed: int
    started_at: datetime | None
    elapsed_s: float = Field(
        ge=0,
        description="Seconds since the first practice throw on the server's wall clock; never "
        "less than its throws show, so never negative when the clock is stepped back.",
    )
    time_limit_s: float
    ended: str | None


class InstructionOut(BaseModel):
    """The next instruction: where the robot stands and, when active, the interval to aim at."""

    state: str
    step_index: int | None
    task: str | None
    condition: str | None
    demonstration_number: int | None
    demonstrations_needed: int | None
    counts: list[int] | None
    target_interval: int | None = Field(description="The interval asked for, 0-based (0: lowest).")
    target_interval_m: tuple[float, float] | None
    base_position_m: float | None
    base_offset_m: float | None
    move: Literal["forward", "backward", "stay"] | None = Field(
        description="The robot's move along its x axis (`forward`: +x); see `toward_target_area`."
    )
    toward_target_area: bool | None = Field(
        default=None,
        description="Whether the move brings the robot closer to the task's target area "
        "(null: it stays). In the backward task `backward` is toward it.",
    )
    robot_to_target_m: float | None
    clamped: bool
    planner_name: str | None
    planner_checksum: str | None
    planner_belief: dict[str, float] | None = Field(
        default=None,
        description="The adaptive planner's current belief about the teacher (interval units).",
    )
    familiarisation: FamiliarisationOut | None
    target_cell: tuple[int, int] | None = Field(
        default=None,
        description="Over two features: the cell asked for as its (distance, lateral) "
        "intervals; `target_interval` is then the cell, row-major.",
    )
    target_lateral_m: tuple[float, float] | None = Field(
        default=None, description="Over two features: the lateral interval asked for (m)."
    )
    base_position_y_m: float | None = Field(
        default=None,
        description="Over two features: where the robot stands sideways (+ its left); the "
        "station's robot moves there as it moves to `base_position_m`.",
    )
    base_offset_y_m: float | None = None
    robot_to_target_y_m: float | None = Field(
        default=None,
        description="Over two features: the target area's lateral offset from the robot.",
    )
    planner: PlannerStatusOut | None = Field(
        default=None,
        description="An active block whose planner is not ready: its state (the block takes "
        "no throw and the robot stays until it is ready); null otherwise.",
    )


class StepOut(BaseModel):
    """One session step with its progress."""

    index: int
    kind: str
    task: str | None
    condition: str | None
    complete: bool
    valid: int
    attempts: int
    counts: list[int] | None = Field(
        default=None,
        description="A block's valid demonstrations per interval (index 0 is the lowest).",
    )
    deviation: float | None = Field(
        default=None,
        description="A block's e_dev (paper eq. 6) of `counts` against the protocol's target.",
    )


class SessionOut(BaseModel):
    """The session: state, progress and the next instruction."""

    participant_id: int
    code: str
    state: str
    current_step: StepOut | None
    steps: list[StepOut]
    robot_base_position_m: float
    robot_base_position_y_m: float | None = Field(
        default=None, description="Over two features: where the robot stands sideways."
    )
    next: InstructionOut
    version: int = Field(description="The session's version; also its ETag (If-Match).")
    robot: RobotOut | None = Field(description="The station's robot (null: none attached).")


class SubmissionOut(BaseModel):
    """The stored demonstration and the next instruction."""

    demonstration: DemonstrationOut
    next: InstructionOut
    state: str
    version: int = Field(description="The session's version after this write (its ETag).")
    robot: RobotOut | None = Field(description="The station's robot (null: none attached).")


class LikertItemOut(BaseModel):
    """A questionnaire item."""

    id: str
    text: str


class QuestionnaireOut(BaseModel):
    """The participant's questionnaire, items in their stored order. Once submitted it
    says only that: no participant code, no items, no answers (``answers`` is null)."""

    participant_code: str | None
    items: list[LikertItemOut]
    scale_min: int
    scale_max: int
    low_label: str
    high_label: str
    open: bool
    submitted: bool
    answers: dict[str, int] | None


class QuestionnaireIn(RequestBody):
    """Every item's score."""

    answers: Annotated[
        dict[Identifier, Annotated[int, Field(strict=True, ge=1, le=10), Whole]],
        Field(max_length=MAX_ITEMS),
        WithJsonSchema(
            {
                "type": "object",
                "description": "Each of the questionnaire's item ids (its `items`), with its "
                "score from `scale_min` to `scale_max`.",
                "maxProperties": MAX_ITEMS,
                "propertyNames": {"pattern": IDENTIFIER_PATTERN},
                "additionalProperties": {"type": "integer", "minimum": 1, "maximum": 10},
            }
        ),
    ]
