"""Erasure on a participant's request, and scrubbing what deleted rows left in the files.

Both run in a worker thread whatever the database: a scrub may wait (up to two seconds) for
SQLite's log readers, and on the event loop that wait would hold up every station. Nothing is
held while it waits (see :mod:`demoshape.store.scrub`), so other requests go on meanwhile.
"""

from __future__ import annotations

from datetime import datetime

from fastapi import APIRouter
from pydantic import BaseModel, Field
from starlette.concurrency import run_in_threadpool

from demoshape.services import erasure
from demoshape.web.deps import Actor, Admin, ContextDep
from demoshape.web.request_body import RequestBody
from demoshape.web.routes.ids import ParticipantId
from demoshape.web.routing import ApiRoute
from demoshape.web.schemas import Reason


class ErasureIn(RequestBody):
    """Why a participant's data are erased (kept in the erasure's audit: nothing personal)."""

    reason: Reason
    vacuum: bool = Field(
        default=False,
        description="On PostgreSQL, rewrite the erased tables (VACUUM (FULL), then CHECKPOINT) "
        "so their files no longer hold the deleted rows; each table is locked while it is "
        "rewritten. Nothing to do on SQLite, which scrubs every time.",
    )


class ScrubOut(BaseModel):
    """What an erasure's traces left in the database's files."""

    scrubbed: bool = Field(
        description="True when no file of the database holds the erased data any more (never "
        "on PostgreSQL, whose pg_wal the app cannot scrub). False: see remains, and scrub "
        "again (POST /api/erasures/scrub) once the cause is gone."
    )
    remains: list[str] = Field(description="Where the erased data may still be, in words.")


class ErasureOut(ScrubOut):
    """The erasure's audit (nothing personal) and what the scrub after it left."""

    erasure_id: int = Field(description="The audit row's id.")
    study_id: int
    erased_at: datetime
    erased_by: str = Field(description="Who erased: the token or system user.")


router = APIRouter(tags=["sessions"], dependencies=[Admin], route_class=ApiRoute)


def _scrub_out(scrub: erasure.Scrub) -> ScrubOut:
    return ScrubOut(scrubbed=scrub.scrubbed, remains=list(scrub.remains))


@router.delete(
    "/api/participants/{participant_id}",
    responses={
        404: {"description": "No such participant; an erased one answers 404 from then on."}
    },
)
async def erase_participant(
    participant_id: ParticipantId, body: ErasureIn, context: ContextDep, actor: Actor
) -> ErasureOut:
    """Erase the participant (an admin's token): their row and every record of them are
    deleted, for good.

    Demonstrations with their planner decisions, session events, questionnaire answers,
    demographics, refused entries and the questionnaire link go; the erasure itself is
    recorded (when, by which token, the reason: nothing personal). The participant then
    answers 404 everywhere, frees their counterbalancing cell, and leaves the exports, the
    analysis and the lists. The answer says whether the database's files still hold the
    erased data (``scrubbed``, ``remains``). Older backups still hold them. Withdrawal keeps
    the data.
    """
    erased = await run_in_threadpool(
        erasure.erase, context, participant_id, body.reason, actor, body.vacuum
    )
    audit = erased.audit
    return ErasureOut(
        erasure_id=audit.id,
        study_id=audit.study_id,
        erased_at=audit.erased_at,
        erased_by=audit.erased_by,
        **_scrub_out(erased.scrub).model_dump(),
    )


@router.post("/api/erasures/scrub")
async def scrub_erasures(context: ContextDep) -> ScrubOut:
    """Scrub what erasures left in the database's files (an admin's token): on SQLite,
    truncate the write-ahead log (once the readers an erasure waited for have ended); on
    PostgreSQL, rewrite the erased tables with VACUUM (FULL), locking each while it is
    rewritten, and CHECKPOINT. PostgreSQL's pg_wal is out of reach: see remains."""
    return _scrub_out(await run_in_threadpool(erasure.scrub, context, True))
