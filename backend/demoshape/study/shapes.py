"""The shapes of the stored records the domain reads, as Protocols.

The domain derives a session from a participant's rows without knowing where they are kept:
the store's models satisfy these Protocols structurally, and tests may pass plain objects.
The price is that a column the domain starts to read is named twice, here and in the model.
"""

from __future__ import annotations

from datetime import datetime
from typing import Any, Protocol


class ParticipantRecord(Protocol):
    """A participant: their orders, questionnaire link and the session's lock version."""

    id: int
    study_id: int
    protocol_version_id: int
    ordinal: int
    code: str
    condition_order: list[Any]
    task_order: list[Any]
    questionnaire_order: list[Any]
    questionnaire_token: str
    override_reason: str | None
    enrolled_at: datetime
    lock_version: int


class DemographicsRecord(Protocol):
    """The optional demographics typed at a participant's enrolment (each may be missing)."""

    age_bracket: str | None
    gender: str | None
    coding_experience: str | None
    ball_throwing_experience: str | None


class DemonstrationRecord(Protocol):
    """One stored throw with the planner's decision it was made under."""

    id: int
    participant_id: int
    step_index: int
    phase: str
    task: str
    condition: str | None
    attempt: int
    landing_distance_m: float | None
    valid: bool
    interval: int | None
    robot_base_position_m: float
    robot_moved_by: str
    recording_lost: str | None
    re_entered_from_step_index: int | None
    counts_before: list[Any] | None
    target_interval: int | None
    lateral_offset_m: float | None
    robot_base_position_y_m: float | None
    target_cell: list[Any] | None
    robot_to_target_m: float | None
    base_offset_m: float | None
    planner_name: str | None
    planner_checksum: str | None
    planner_belief: dict[str, Any] | None
    has_trajectory: bool
    joints: list[Any] | None
    hand_poses: list[Any] | None
    created_at: datetime
    idempotency_key: str | None
    request_sha256: str | None
    replaces_id: int | None
    voided_at: datetime | None
    void_reason: str | None


class SessionEventRecord(Protocol):
    """An appended session event (pause, resume, withdraw, familiarisation ended)."""

    participant_id: int
    kind: str
    step_index: int
    reason: str | None
    created_at: datetime


class AnswersRecord(Protocol):
    """A participant's questionnaire submission."""

    answers: dict[str, Any]
    submitted_at: datetime


class RefusedEntryRecord(Protocol):
    """A throw a station typed that the server refused, open until re-entered or dismissed."""

    id: int
    participant_id: int
    idempotency_key: str
    landing_distance_m: float | None
    robot_base_position_m: float | None
    lateral_offset_m: float | None
    robot_base_position_y_m: float | None
    instruction: dict[str, Any]
    station: str
    status: int
    reason: str
    typed_at: datetime
    created_at: datetime
    closed_at: datetime | None
    resolution: str | None
    dismiss_reason: str | None
    demonstration_id: int | None
