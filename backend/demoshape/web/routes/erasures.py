"""Erasure on a participant's request, and scrubbing what deleted rows left in the files.

Both run in a worker thread whatever the database: a scrub may wait (up to two seconds) for
SQLite's log readers, and on the event loop that wait would hold up every station. Nothing is
held while it waits (see :mod:`demoshape.store.scrub`), so other requests go on meanwhile.
"""

from __future__ import annotations

from fastapi import APIRouter
from starlette.concurrency import run_in_threadpool

from demoshape.services import erasure
from demoshape.web.deps import Actor, Admin, ContextDep
from demoshape.web.erasure_schemas import ErasureIn, ErasureOut, ScrubOut
from demoshape.web.routes.ids import ParticipantId
from demoshape.web.routing import ApiRoute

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
