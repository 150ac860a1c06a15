"""The JSON export (``GET /api/studies/{id}/export?format=json``) as a response model.

The export is written by :func:`~demoshape.services.exports.to_json` and sent as the file it
is (indented, ``Content-Disposition: attachment``), one of four formats of the same route; the
model types it in the OpenAPI document only, so the file's bytes are those of the dicts and a
large study is not validated a second time on the way out. The price: nothing checks the
model against the file at run time, so ``tests/web/test_api_export_json.py`` validates real
exports with it (``extra="forbid"``: a key the model does not name fails there).
"""

from __future__ import annotations

from typing import Any

from pydantic import BaseModel, ConfigDict, Field


class _Out(BaseModel):
    model_config = ConfigDict(extra="forbid")


class ExportedStudyOut(_Out):
    """The study exported."""

    id: int
    name: str
    created_at: str


class ExportedProtocolOut(_Out):
    """The study's current protocol version."""

    version: int
    checksum: str
    body: dict[str, Any] = Field(description="The protocol, as `POST /api/studies` takes it.")


class ExportedDemographicsOut(_Out):
    """The demographics typed at enrolment (each null when not given)."""

    age_bracket: str | None
    gender: str | None
    coding_experience: str | None
    ball_throwing_experience: str | None


class ExportedExclusionOut(_Out):
    """A decision to exclude a questionnaire answer from the analysis, or to count it again."""

    excluded: bool
    reason: str
    decided_by: str
    created_at: str


class ExportedQuestionnaireOut(_Out):
    """A questionnaire answer, whether it is excluded now, and every decision on it."""

    answers: dict[str, int]
    submitted_at: str
    excluded: bool
    exclusions: list[ExportedExclusionOut]


class ExportedBriefingOut(_Out):
    """A condition's briefing shown at the start of a block."""

    step_index: int
    condition: str
    shown_at: str


class ExportedEventOut(_Out):
    """A step the session took (a pause, a withdrawal, a block's end, ...)."""

    kind: str
    step_index: int
    reason: str | None
    created_at: str


class ExportedDecisionOut(_Out):
    """The planner's decision a demonstration was made under."""

    counts_before: list[int] | None
    target_interval: int | None
    target_cell: list[int] | None
    robot_to_target_m: float | None
    base_offset_m: float | None
    planner_name: str | None
    planner_checksum: str | None
    planner_belief: dict[str, Any] | None


class ExportedDemonstrationOut(_Out):
    """A demonstration, its decision and its trajectory (over two features with the lateral
    offset and the robot's y; null over one)."""

    id: int
    phase: str
    task: str
    condition: str | None
    step_index: int
    attempt: int
    landing_distance_m: float | None
    valid: bool
    interval: int | None
    robot_base_position_m: float
    robot_moved_by: str
    recording_lost: str | None
    re_entered_from_step_index: int | None
    lateral_offset_m: float | None
    robot_base_position_y_m: float | None
    decision: ExportedDecisionOut
    joints: list[Any] | None
    hand_poses: list[Any] | None
    created_at: str
    voided_at: str | None
    void_reason: str | None
    replaces_id: int | None


class ExportedRefusedEntryOut(_Out):
    """A refused entry, open or closed."""

    id: int
    key: str
    landing_distance_m: float | None
    robot_base_position_m: float | None
    lateral_offset_m: float | None
    robot_base_position_y_m: float | None
    instruction: dict[str, Any]
    station: str
    status: int
    reason: str
    typed_at: str
    created_at: str
    closed_at: str | None
    resolution: str | None
    dismiss_reason: str | None
    demonstration_id: int | None


class ExportedParticipantOut(_Out):
    """A participant with everything stored about them."""

    id: int
    ordinal: int
    code: str
    condition_order: list[str]
    task_order: list[str]
    override_reason: str | None
    questionnaire_order: list[str]
    enrolled_at: str
    state: str
    e_dev: dict[str, dict[str, float]] = Field(
        description="e_dev per condition and task, for each complete block."
    )
    demographics: ExportedDemographicsOut | None
    questionnaire: ExportedQuestionnaireOut | None
    briefings_shown: list[ExportedBriefingOut]
    events: list[ExportedEventOut]
    demonstrations: list[ExportedDemonstrationOut]
    refused_entries: list[ExportedRefusedEntryOut]


class StudyExportOut(_Out):
    """Everything stored about a study (``schema_version`` names the layout)."""

    schema_version: str
    study: ExportedStudyOut
    protocol: ExportedProtocolOut
    participants: list[ExportedParticipantOut]
