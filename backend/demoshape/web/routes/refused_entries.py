"""A participant's refused entries: throws a station queued that the server would not store.

Recording and dismissing one changes no session state, so neither takes ``If-Match`` nor
advances the session's version; re-entering one is a normal submission that names it
(``resolves_refused_entry_id`` on ``POST .../demonstrations``).
"""

from __future__ import annotations

from datetime import datetime
from typing import Annotated, Any

from fastapi import APIRouter, Path, Response
from pydantic import AwareDatetime, BaseModel, Field

from demoshape.services import refused_entries
from demoshape.services.refused_entries import RETRIED_STATUSES, Resolution
from demoshape.services.transactions import run_transaction
from demoshape.study.records import measured
from demoshape.study.shapes import RefusedEntryRecord
from demoshape.study.text import PlainText
from demoshape.web.deps import ContextDep, Experimenter
from demoshape.web.json_types import Whole
from demoshape.web.request_body import RequestBody
from demoshape.web.routes.ids import MAX_ID, ParticipantId
from demoshape.web.routing import ApiRoute
from demoshape.web.schemas import Distance, Position, Reason, ShortText

Count = Annotated[int, Field(strict=True, ge=0, le=10_000), Whole]
_NOT_RETRIED: dict[str, Any] = {"not": {"enum": sorted(RETRIED_STATUSES)}}
TWO_FEATURE_FIELDS = ("target_cell", "base_position_y_m")
EntryKey = Annotated[
    str, Field(strict=True, min_length=1, max_length=200, pattern=r"^[\x21-\x7e]+$")
]


class ShownInstruction(RequestBody):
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


class RefusedEntryIn(RequestBody):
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


class DismissalIn(RequestBody):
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
    resolution: Resolution | None
    dismiss_reason: str | None
    demonstration_id: int | None


router = APIRouter(
    prefix="/api/participants",
    tags=["sessions"],
    dependencies=[Experimenter],
    route_class=ApiRoute,
)

RefusalId = Annotated[int, Path(ge=1, le=MAX_ID, description="A refused entry's id.")]


def refused_entry_out(entry: RefusedEntryRecord) -> RefusedEntryOut:
    """The body of a stored refused entry."""
    resolution = entry.resolution
    return RefusedEntryOut(
        id=entry.id,
        participant_id=entry.participant_id,
        key=entry.idempotency_key,
        **measured(entry),
        instruction=ShownInstruction.model_validate(entry.instruction),
        station=entry.station,
        status=entry.status,
        reason=entry.reason,
        typed_at=entry.typed_at,
        created_at=entry.created_at,
        closed_at=entry.closed_at,
        resolution=None if resolution is None else refused_entries.resolution(resolution),
        dismiss_reason=entry.dismiss_reason,
        demonstration_id=entry.demonstration_id,
    )


@router.get("/{participant_id}/refused-entries")
async def list_refused_entries(
    participant_id: ParticipantId, context: ContextDep
) -> list[RefusedEntryOut]:
    """The participant's refused entries nobody has dealt with yet, oldest first."""
    entries = await run_transaction(context, refused_entries.open_entries, participant_id)
    return [refused_entry_out(e) for e in entries]


@router.post("/{participant_id}/refused-entries", status_code=201)
async def record_refused_entry(
    participant_id: ParticipantId, body: RefusedEntryIn, context: ContextDep, response: Response
) -> RefusedEntryOut:
    """Keep a queued entry the server refused until it is re-entered or dismissed.

    Recording the same entry (its ``key``) again stores nothing and answers with the first
    record (header ``Idempotent-Replayed: true``). The session's version is left alone.
    """
    refusal = refused_entries.Refusal(
        **measured(body),
        key=body.key,
        instruction=body.instruction.stored(),
        station=body.station,
        status=body.status,
        reason=body.reason,
        typed_at=body.typed_at,
    )
    recorded = await run_transaction(context, refused_entries.record, participant_id, refusal)
    if recorded.replayed:
        response.headers["Idempotent-Replayed"] = "true"
    return refused_entry_out(recorded.entry)


@router.post("/{participant_id}/refused-entries/{refusal_id}/dismissal")
async def dismiss_refused_entry(
    participant_id: ParticipantId, refusal_id: RefusalId, body: DismissalIn, context: ContextDep
) -> RefusedEntryOut:
    """Close a refused entry without storing it, with a reason (409 once dealt with)."""
    entry = await run_transaction(
        context, refused_entries.dismiss, participant_id, refusal_id, body.reason
    )
    return refused_entry_out(entry)
