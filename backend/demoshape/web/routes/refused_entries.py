"""A participant's refused entries: throws a station queued that the server would not store.

Recording and dismissing one changes no session state, so neither takes ``If-Match`` nor
advances the session's version; re-entering one is a normal submission that names it
(``resolves_refused_entry_id`` on ``POST .../demonstrations``).
"""

from __future__ import annotations

from typing import Annotated

from fastapi import APIRouter, Path, Response

from demoshape.services import refused_entries
from demoshape.services.transactions import run_transaction
from demoshape.study.records import measured
from demoshape.study.shapes import RefusedEntryRecord
from demoshape.web.deps import ContextDep, Experimenter
from demoshape.web.refused_schemas import (
    DismissalIn,
    RefusedEntryIn,
    RefusedEntryOut,
    ShownInstruction,
)
from demoshape.web.routes.ids import MAX_ID, ParticipantId
from demoshape.web.routing import ApiRoute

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
