"""Request and response bodies of the refused entries.

Request and response bodies of the refused entries: a throw a station typed that the server
refused, kept until re-entered or dismissed.
"""

from __future__ import annotations

from datetime import datetime
from typing import Annotated, Any, Literal

from pydantic import AwareDatetime, BaseModel, Field

from demoshape.services.refused_entries import RETRIED_STATUSES
from demoshape.study.text import PlainText
from demoshape.web.json_types import Whole
from demoshape.web.schemas import Distance, Position, Reason, ShortText, _In

Count = Annotated[int, Field(strict=True, ge=0, le=10_000), Whole]
_NOT_RETRIED: dict[str, Any] = {"not": {"enum": sorted(RETRIED_STATUSES)}}
TWO_FEATURE_FIELDS = ("target_cell", "base_position_y_m")
EntryKey = Annotated[
    str, Field(strict=True, min_length=1, max_length=200, pattern=r"^[\x21-\x7e]+$")
]


class ShownInstruction(_In):
    """The instruction a station showed when an entry was typed (as the session gave it)."""

    state: ShortText
    step_index: Count | None = None
    task: ShortText | None = None
    condition: ShortText | None = None
    demonstration_number: Count | None = None
    demonstrations_needed: Count | None = None
    target_interval: Count | None = None
    base_position_m: Position | None = None
    target_cell: tuple[Count, Count] | None = Field(
        default=None, description="Over two features: the cell asked for, as its two intervals."
    )
    base_position_y_m: Position | None = Field(
        default=None, description="Over two features: where the robot was told to stand sideways."
    )

    def stored(self) -> dict[str, Any]:
        """The instruction as kept: the fields of two features only when given, so that a
        refusal over one feature is kept exactly as before they existed."""
        unset = {name for name in TWO_FEATURE_FIELDS if getattr(self, name) is None}
        return self.model_dump(exclude=unset)


class RefusedEntryIn(_In):
    """A queued entry the server refused: the entry as typed, what it was typed under, why."""

    key: EntryKey = Field(
        description="The queued entry's Idempotency-Key; recording it again stores nothing."
    )
    landing_distance_m: Distance | None
    robot_base_position_m: Position | None = Field(
        description="Where the robot stood, as the station showed it, when the entry was typed."
    )
    lateral_offset_m: Position | None = Field(
        default=None,
        description="Over two features: the lateral offset as typed (+ to the robot's left).",
    )
    robot_base_position_y_m: Position | None = Field(
        default=None,
        description="Over two features: where the robot stood sideways when the entry was typed.",
    )
    instruction: ShownInstruction
    station: Annotated[str, Field(strict=True, min_length=1, max_length=120), PlainText]
    status: Annotated[int, Field(strict=True, ge=400, le=499), Whole] = Field(
        description="The status of the refusal (a 4xx other than 401 and 429).",
        json_schema_extra=_NOT_RETRIED,
    )
    reason: Reason = Field(description="The server's reason, as its problem said.")
    typed_at: AwareDatetime


class DismissalIn(_In):
    """Why a refused entry is dismissed without being stored."""

    reason: Reason


class RefusedEntryOut(BaseModel):
    """A refused entry: open until re-entered (``demonstration_id``) or dismissed."""

    id: int
    participant_id: int
    key: str
    landing_distance_m: float | None
    robot_base_position_m: float | None
    lateral_offset_m: float | None = Field(
        default=None, description="Over two features: the lateral offset typed (null over one)."
    )
    robot_base_position_y_m: float | None = Field(
        default=None, description="Over two features: the robot's y when typed (null over one)."
    )
    instruction: ShownInstruction
    station: str
    status: int
    reason: str
    typed_at: datetime
    created_at: datetime
    closed_at: datetime | None
    resolution: Literal["re-entered", "dismissed"] | None
    dismiss_reason: str | None
    demonstration_id: int | None
