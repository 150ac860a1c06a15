"""Studies: create, rename, archive, replace a protocol before enrolment, read, find.

Studies: create one from a protocol, rename or archive it, replace its protocol before
enrolment, read them, find one by id or name.

Names are unique, checked here under :func:`repo.lock_study_names` rather than by a unique
index (a database made before names were unique may hold duplicates, see migration 0006): the
price is that study creations and renames take turns, which is rare enough not to matter.
"""

from __future__ import annotations

from collections import defaultdict
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from datetime import datetime
from typing import Any

from sqlalchemy.orm import Session

from demoshape.services import planners
from demoshape.services.context import ServiceContext
from demoshape.services.lookups import find_study, latest_protocol
from demoshape.services.planner_solves import status_of
from demoshape.services.records_cache import SessionRecords
from demoshape.services.session_state import cached_records, snapshot_of
from demoshape.store import planner_solves as solves
from demoshape.store import repositories as repo
from demoshape.store.models import ProtocolVersion, Study
from demoshape.study.errors import (
    NotFoundError,
    PlannerUnavailableError,
    StateConflictError,
    StudyError,
)
from demoshape.study.names import checked_name, default_name, is_id
from demoshape.study.planner_state import READY, PlannerStatus
from demoshape.study.protocol import Protocol
from demoshape.study.session import State, derive

FROZEN = "the protocol is frozen: participants are enrolled"


@dataclass(frozen=True)
class ParticipantCounts:
    """How many participants a study enrolled (withdrawn and done ones included), how many
    finished their session and how many withdrew."""

    enrolled: int = 0
    done: int = 0
    withdrawn: int = 0


@dataclass(frozen=True)
class StudyInfo:
    """A study with its current protocol version, its participants' counts and the state of
    its planner."""

    id: int
    name: str
    created_at: datetime
    archived_at: datetime | None
    protocol_version: int
    protocol_checksum: str
    protocol_body: dict[str, Any]
    protocol: Protocol
    counts: ParticipantCounts
    planner: PlannerStatus = READY

    @property
    def participants(self) -> int:
        """How many participants the study enrolled."""
        return self.counts.enrolled


def create_study(context: ServiceContext, protocol: Protocol, name: str | None = None) -> StudyInfo:
    """A new study with ``protocol`` as version 1; its planner is prepared and loaded first
    (so that no submission loads it), or, for an exact policy too large for a request when
    the context solves in the background, solved off the request path: the study is stored
    at once, its planner ``solving``."""
    prepared, solve = _prepared(context, protocol)
    with context.database.writing() as session:
        now = context.clock()
        study = Study(name=claim_name(session, name, prepared.name), created_at=now)
        session.add(study)
        session.flush()
        version = _protocol_row(study.id, 1, prepared, now)
        session.add(version)
        session.flush()
        status = _requested(context, session, solve)
        info = _info(context, study, version, ParticipantCounts(), status)
    if solve is not None:
        context.solver.wake()
    return info


def _prepared(
    context: ServiceContext, protocol: Protocol
) -> tuple[Protocol, planners.BackgroundSolve | None]:
    """The protocol with its planner prepared and loaded, or as it is with the solve it
    waits for (see :func:`create_study`)."""
    solve = planners.background_solve(protocol, context.data_dir)
    if solve is not None and context.background_solves:
        return protocol, solve
    prepared = planners.prepare(protocol, context.data_dir)
    context.active_planner(prepared)
    return prepared, None


def _requested(
    context: ServiceContext, session: Session, solve: planners.BackgroundSolve | None
) -> PlannerStatus:
    """Ask for ``solve`` in the transaction that stores its study; the planner's state."""
    if solve is None:
        return READY
    solves.request(session, solve.policy, solve.problem, solve.objective, context.clock())
    row = solves.row_of(session, solve.policy)
    return READY if row is None else status_of(row)


def claim_name(session: Session, name: str | None, default: str) -> str:
    """The name a new study gets, inside the transaction that stores it: ``name`` (409 when
    a study has it), else ``default`` made unique (``"... (2)"``). Writers take turns from here
    to the end of the transaction."""
    repo.lock_study_names(session)
    taken = repo.study_names(session)
    if name is None:
        return default_name(checked_name(default, "protocol.name"), taken)
    chosen = checked_name(name)
    if chosen in taken:
        raise StateConflictError(f"a study named {chosen!r} already exists")
    return chosen


def update_study(
    context: ServiceContext, study_id: int, name: str | None, archived: bool | None
) -> StudyInfo:
    """Rename the study and/or archive it (kept whole, refusing enrolment) or unarchive it;
    the protocol and its checksum stay as they are."""
    with context.database.writing() as session:
        if name is not None:
            repo.lock_study_names(session)
        study = find_study(session, study_id, lock=True)
        if name is not None:
            chosen = checked_name(name)
            if any(s.id != study_id for s in repo.studies_named(session, chosen)):
                raise StateConflictError(f"a study named {chosen!r} already exists")
            study.name = chosen
        if archived is not None and archived != (study.archived_at is not None):
            study.archived_at = context.clock() if archived else None
        session.flush()
        return _one_info(context, session, study)


def check_replaceable(context: ServiceContext, study_id: int) -> None:
    """Refuse at once the replacement of a study's protocol that :func:`replace_protocol`
    would refuse whatever the protocol: no such study (404), participants enrolled (409)."""
    with context.database.reading() as session:
        find_study(session, study_id)
        if repo.participant_count(session, study_id) > 0:
            raise StateConflictError(FROZEN)


def replace_protocol(context: ServiceContext, study_id: int, protocol: Protocol) -> StudyInfo:
    """A new protocol version; refused once a participant is enrolled (frozen). Its planner
    is prepared as :func:`create_study` prepares it."""
    prepared, solve = _prepared(context, protocol)
    with context.database.writing() as session:
        study = find_study(session, study_id)
        if repo.participant_count(session, study_id) > 0:
            raise StateConflictError(FROZEN)
        latest = repo.latest_protocol(session, study_id)
        number = 1 if latest is None else latest.version + 1
        row = _protocol_row(study_id, number, prepared, context.clock())
        session.add(row)
        session.flush()
        status = _requested(context, session, solve)
        info = _info(context, study, row, ParticipantCounts(), status)
    if solve is not None:
        context.solver.wake()
    return info


def ensure_planners(context: ServiceContext) -> list[str]:
    """Prepare (solve if missing) and load every study's planner; returns the problems.

    An exact policy too large for a request is left to the solvers (solving): the solves of
    the previous run are freed, and so resumed, and the failed ones are tried again. A study
    whose planner cannot be made ready is reported, not fatal: its active blocks answer 503
    until the file is back.
    """
    with context.database.reading() as session:
        versions = [
            (v.study_id, context.protocol_of(v)) for v in repo.all_latest_protocols(session)
        ]
    problems: list[str] = []
    waiting: dict[str, planners.BackgroundSolve] = {}
    for study_id, protocol in versions:
        try:
            solve = planners.background_solve(protocol, context.data_dir)
            if solve is not None:
                waiting[solve.policy] = solve
                continue
            planners.prepare(protocol, context.data_dir)
            context.planners.get(protocol)
        except StudyError as exc:
            problems.append(f"study {study_id}: {exc}")
    with context.database.writing() as session:
        solves.free_all(session)
        for solve in waiting.values():
            solves.request(session, solve.policy, solve.problem, solve.objective, context.clock())
    return problems


def study(context: ServiceContext, study_id: int) -> StudyInfo:
    """A study, its current protocol version and its number of participants."""
    with context.database.reading() as session:
        return _one_info(context, session, find_study(session, study_id))


def studies(context: ServiceContext, include_archived: bool = False) -> list[StudyInfo]:
    """Every study (the archived ones only with ``include_archived``), oldest first."""
    with context.database.reading() as session:
        rows = [s for s in repo.studies(session) if include_archived or s.archived_at is None]
        versions = {v.study_id: v for v in repo.all_latest_protocols(session)}
        return _infos(context, session, rows, versions)


def study_by_reference(context: ServiceContext, reference: str) -> StudyInfo:
    """The study ``reference`` names: all digits is an id, anything else a name.

    NotFoundError for an unknown id or name, StateConflictError for a name several studies
    have; both messages name the candidates' ids.
    """
    value = reference.strip()
    if is_id(value):
        return study(context, int(value))
    with context.database.reading() as session:
        every = [(s.id, s.name) for s in repo.studies(session)]
    ids = [i for i, n in every if n == value]
    if not ids:
        known = ", ".join(f"{i} ({n!r})" for i, n in every) or "none"
        raise NotFoundError(f"there is no study named {value!r}; the studies' ids: {known}")
    if len(ids) > 1:
        listed = ", ".join(str(i) for i in ids)
        raise StateConflictError(
            f"{len(ids)} studies are named {value!r} (ids {listed}): give the id instead"
        )
    return study(context, ids[0])


def _one_info(context: ServiceContext, session: Session, row: Study) -> StudyInfo:
    return _infos(context, session, [row], {row.id: latest_protocol(session, row.id)})[0]


def _infos(
    context: ServiceContext,
    session: Session,
    rows: Sequence[Study],
    versions: Mapping[int, ProtocolVersion],
) -> list[StudyInfo]:
    """The studies ``rows`` with their newest protocol versions ``versions`` and their
    participants' counts: a fixed number of queries, however many studies and participants."""
    participants = repo.participants_of(session, [row.id for row in rows])
    policies = {name: status_of(r) for name, r in solves.every_row(session).items()}
    states: dict[int, list[State]] = defaultdict(list)
    for records in cached_records(context, session, participants):
        states[records.participant.study_id].append(_state(context, records))
    infos = []
    for row in rows:
        version = versions.get(row.id)
        if version is None:
            raise NotFoundError(f"study {row.id} has no protocol")
        counts = ParticipantCounts(
            enrolled=len(states[row.id]),
            done=states[row.id].count(State.DONE),
            withdrawn=states[row.id].count(State.WITHDRAWN),
        )
        status = context.planners.status(context.protocol_of(version), policies)
        infos.append(_info(context, row, version, counts, status))
    return infos


def _state(context: ServiceContext, records: SessionRecords) -> State:
    """The session's state: from the cached session, else derived with its instruction (and
    cached when timeless), else, when the active planner is unavailable, without one (a
    missing planner file must not take the studies list down)."""
    try:
        return snapshot_of(context, records).view.state
    except PlannerUnavailableError:
        protocol = context.protocol_of_participant(records.participant)
        view = derive(
            protocol,
            records.participant,
            records.demonstrations,
            records.events,
            records.answered,
            context.clock(),
        )
        return view.state


def _info(
    context: ServiceContext,
    row: Study,
    version: ProtocolVersion,
    counts: ParticipantCounts,
    planner: PlannerStatus = READY,
) -> StudyInfo:
    return StudyInfo(
        id=row.id,
        name=row.name,
        created_at=row.created_at,
        archived_at=row.archived_at,
        protocol_version=version.version,
        protocol_checksum=version.checksum,
        protocol_body=version.body,
        protocol=context.protocol_of(version),
        counts=counts,
        planner=planner,
    )


def _protocol_row(
    study_id: int, version: int, protocol: Protocol, now: datetime
) -> ProtocolVersion:
    return ProtocolVersion(
        study_id=study_id,
        version=version,
        body=protocol.model_dump(mode="json"),
        checksum=protocol.checksum(),
        created_at=now,
    )
