"""Studies: create one from a protocol, replace its protocol before enrolment, read them."""

from __future__ import annotations

from dataclasses import dataclass
from datetime import datetime
from typing import Any

from sqlalchemy.orm import Session

from demoshape.services import planners
from demoshape.services.context import ServiceContext
from demoshape.services.lookups import find_study, latest_protocol
from demoshape.store import repositories as repo
from demoshape.store.models import ProtocolVersion, Study
from demoshape.study.errors import NotFoundError, StateConflictError, StudyError
from demoshape.study.protocol import Protocol


@dataclass(frozen=True)
class StudyInfo:
    """A study with its current protocol version and how many participants it enrolled."""

    id: int
    name: str
    created_at: datetime
    protocol_version: int
    protocol_checksum: str
    protocol_body: dict[str, Any]
    protocol: Protocol
    participants: int


def create_study(context: ServiceContext, protocol: Protocol, name: str | None = None) -> StudyInfo:
    """A new study with ``protocol`` as version 1; its planner is prepared and loaded first
    (so that no submission loads it)."""
    prepared = planners.prepare(protocol, context.data_dir)
    context.active_planner(prepared)
    with context.database.writing() as session:
        now = context.clock()
        study = Study(name=name or prepared.name, created_at=now)
        session.add(study)
        session.flush()
        version = _protocol_row(study.id, 1, prepared, now)
        session.add(version)
        session.flush()
        return _info(context, study, version, 0)


def replace_protocol(context: ServiceContext, study_id: int, protocol: Protocol) -> StudyInfo:
    """A new protocol version; refused once a participant is enrolled (frozen)."""
    prepared = planners.prepare(protocol, context.data_dir)
    context.active_planner(prepared)
    with context.database.writing() as session:
        study = find_study(session, study_id)
        if repo.participant_count(session, study_id) > 0:
            raise StateConflictError("the protocol is frozen: participants are enrolled")
        latest = repo.latest_protocol(session, study_id)
        number = 1 if latest is None else latest.version + 1
        row = _protocol_row(study_id, number, prepared, context.clock())
        session.add(row)
        session.flush()
        return _info(context, study, row, 0)


def ensure_planners(context: ServiceContext) -> list[str]:
    """Prepare (solve if missing) and load every study's planner; returns the problems.

    A study whose planner cannot be made ready is reported, not fatal: its active blocks
    answer 503 until the file is back.
    """
    with context.database.reading() as session:
        versions = [
            (v.study_id, context.protocol_of(v)) for v in repo.all_latest_protocols(session)
        ]
    problems: list[str] = []
    for study_id, protocol in versions:
        try:
            planners.prepare(protocol, context.data_dir)
            context.planners.get(protocol)
        except StudyError as exc:
            problems.append(f"study {study_id}: {exc}")
    return problems


def study(context: ServiceContext, study_id: int) -> StudyInfo:
    """A study, its current protocol version and its number of participants."""
    with context.database.reading() as session:
        return _read_info(context, session, find_study(session, study_id))


def studies(context: ServiceContext) -> list[StudyInfo]:
    """Every study with its current protocol version."""
    with context.database.reading() as session:
        return [_read_info(context, session, s) for s in repo.studies(session)]


def study_named(context: ServiceContext, name: str) -> StudyInfo:
    """The one study called ``name`` (NotFoundError if none, StateConflictError if several)."""
    with context.database.reading() as session:
        ids = [s.id for s in repo.studies(session) if s.name == name]
    if not ids:
        raise NotFoundError(f"there is no study named {name!r}")
    if len(ids) > 1:
        raise StateConflictError(f"{len(ids)} studies are named {name!r} (ids {ids})")
    return study(context, ids[0])


def _read_info(context: ServiceContext, session: Session, row: Study) -> StudyInfo:
    version = latest_protocol(session, row.id)
    return _info(context, row, version, repo.participant_count(session, row.id))


def _info(
    context: ServiceContext, row: Study, version: ProtocolVersion, participants: int
) -> StudyInfo:
    return StudyInfo(
        id=row.id,
        name=row.name,
        created_at=row.created_at,
        protocol_version=version.version,
        protocol_checksum=version.checksum,
        protocol_body=version.body,
        protocol=context.protocol_of(version),
        participants=participants,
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
