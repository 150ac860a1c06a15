"""Queries and writes over the models, one function per question the application asks."""

from __future__ import annotations

from collections.abc import Sequence
from functools import cache
from typing import TypeVar

from sqlalchemy import (
    ColumnElement,
    Insert,
    Subquery,
    bindparam,
    func,
    insert,
    inspect,
    select,
    text,
    update,
)
from sqlalchemy.orm import Session, make_transient_to_detached, undefer
from sqlalchemy.orm.attributes import set_committed_value

from demoshape.store.erasure import highest_ordinal
from demoshape.store.models import (
    ApiToken,
    Base,
    Demographics,
    Demonstration,
    Participant,
    ProtocolVersion,
    QuestionnaireResponse,
    SessionEvent,
    Study,
    User,
)

RowT = TypeVar("RowT", bound=Demonstration | SessionEvent)
_IN_CHUNK = 500
"""Ids per ``IN (...)``: far below SQLite's and PostgreSQL's limits on bound parameters."""


def study(session: Session, study_id: int) -> Study | None:
    """The study with ``study_id``."""
    return session.get(Study, study_id)


def locked_study(session: Session, study_id: int) -> Study | None:
    """The study with its row locked to the end of the transaction (``SELECT ... FOR UPDATE``).

    Enrolments in one study then take turns on PostgreSQL, so each sees the ones before it;
    SQLite's writers take turns anyway (the clause is left out there).
    """
    return session.scalars(select(Study).where(Study.id == study_id).with_for_update()).first()


def studies(session: Session) -> Sequence[Study]:
    """Every study, oldest first."""
    return session.scalars(select(Study).order_by(Study.id)).all()


def lock_study_names(session: Session) -> None:
    """Make the writers of study names take turns until the transaction ends.

    On PostgreSQL the studies table is locked against other writers (reads and enrolments'
    row locks go on); SQLite's writers take turns anyway.
    """
    if session.get_bind().dialect.name == "postgresql":
        session.execute(text("LOCK TABLE studies IN SHARE ROW EXCLUSIVE MODE"))


def study_names(session: Session) -> set[str]:
    """Every study's name."""
    return set(session.scalars(select(Study.name)).all())


def studies_named(session: Session, name: str) -> Sequence[Study]:
    """The studies called ``name``, oldest first (several only in databases made before
    names were unique)."""
    return session.scalars(select(Study).where(Study.name == name).order_by(Study.id)).all()


def latest_protocol(session: Session, study_id: int) -> ProtocolVersion | None:
    """The study's newest protocol version."""
    query = (
        select(ProtocolVersion)
        .where(ProtocolVersion.study_id == study_id)
        .order_by(ProtocolVersion.version.desc())
        .limit(1)
    )
    return session.scalars(query).first()


def _newest_versions() -> tuple[Subquery, ColumnElement[bool]]:
    newest = (
        select(ProtocolVersion.study_id, func.max(ProtocolVersion.version).label("version"))
        .group_by(ProtocolVersion.study_id)
        .subquery()
    )
    on = (ProtocolVersion.study_id == newest.c.study_id) & (
        ProtocolVersion.version == newest.c.version
    )
    return newest, on


def all_latest_protocols(session: Session) -> Sequence[ProtocolVersion]:
    """The newest protocol version of every study."""
    return session.scalars(select(ProtocolVersion).join(*_newest_versions())).all()


# Built once: the health check runs it at every poll, and building costs more than running.
_LATEST_KEYS = (
    select(ProtocolVersion.study_id, ProtocolVersion.id, ProtocolVersion.checksum)
    .join(*_newest_versions())
    .order_by(ProtocolVersion.study_id)
)


def latest_protocol_keys(session: Session) -> list[tuple[int, int, str]]:
    """Study id, row id and checksum of every study's newest protocol (not the body)."""
    return [
        (study_id, row_id, checksum) for study_id, row_id, checksum in session.execute(_LATEST_KEYS)
    ]


def participant(session: Session, participant_id: int, *, lock: bool = False) -> Participant | None:
    """The participant with ``participant_id``; ``lock`` holds its row (see :func:`locked_study`).

    Writes to one participant then take turns on PostgreSQL as they do on SQLite.
    """
    return session.get(Participant, participant_id, with_for_update=lock)


def participant_by_questionnaire_token(
    session: Session, token: str, *, lock: bool = False
) -> Participant | None:
    """The participant whose questionnaire link carries ``token`` (``lock``: as above)."""
    query = select(Participant).where(Participant.questionnaire_token == token)
    return session.scalars(query.with_for_update() if lock else query).first()


def participants(session: Session, study_id: int) -> Sequence[Participant]:
    """The study's participants in enrolment order."""
    query = select(Participant).where(Participant.study_id == study_id)
    return session.scalars(query.order_by(Participant.ordinal)).all()


def participants_of(session: Session, study_ids: Sequence[int]) -> list[Participant]:
    """The participants of the studies ``study_ids``, by study and in enrolment order."""
    rows = [
        row
        for chunk in _chunks(study_ids)
        for row in session.scalars(select(Participant).where(Participant.study_id.in_(chunk)))
    ]
    return sorted(rows, key=lambda row: (row.study_id, row.ordinal))


def participant_count(session: Session, study_id: int) -> int:
    """How many participants the study has enrolled (withdrawn ones included)."""
    query = select(func.count()).where(Participant.study_id == study_id)
    return int(session.scalar(query) or 0)


def next_ordinal(session: Session, study_id: int) -> int:
    """The enrolment number of the study's next participant (1-based); an erased
    participant's number is not given again."""
    return highest_ordinal(session, study_id) + 1


def withdrawn_ids(session: Session, study_id: int) -> set[int]:
    """Ids of the study's participants who withdrew."""
    query = (
        select(SessionEvent.participant_id)
        .join(Participant, Participant.id == SessionEvent.participant_id)
        .where(Participant.study_id == study_id, SessionEvent.kind == "withdraw")
    )
    return set(session.scalars(query).all())


_PARTICIPANTS = Participant.metadata.tables[Participant.__tablename__]
_PARTICIPANT_ATTRIBUTES = tuple(inspect(Participant).attrs.keys())
# Built once, in Core, and run on the session's connection: every write to a session runs
# them, and the ORM's statement building, compile-cache look-up, autoflush and unit of work
# cost several times the statements themselves.
_BUMP_LOCK = (
    update(_PARTICIPANTS)
    .where(
        _PARTICIPANTS.c.id == bindparam("pid"), _PARTICIPANTS.c.lock_version == bindparam("seen")
    )
    .values(lock_version=bindparam("next"))
)
_LOCK_VERSION = (
    select(_PARTICIPANTS.c.lock_version)
    .where(_PARTICIPANTS.c.id == bindparam("pid"))
    .with_for_update()
)


def locked_lock_version(session: Session, participant_id: int) -> int | None:
    """The participant's stored lock version, holding its row as ``participant(lock=True)``."""
    version = session.connection().execute(_LOCK_VERSION, {"pid": participant_id}).scalar()
    return None if version is None else int(version)


def advance_lock_version(session: Session, participant_id: int, seen: int) -> bool:
    """Move the participant's lock version from ``seen`` to ``seen + 1``; ``False`` if it was
    no longer ``seen`` (a conflict). Loaded objects are left as they are."""
    params = {"pid": participant_id, "seen": seen, "next": seen + 1}
    result = session.connection().execute(_BUMP_LOCK, params)
    return bool(result.rowcount == 1)


def with_lock_version(record: Participant, version: int) -> Participant:
    """A detached copy of ``record`` at lock ``version`` (``record`` itself is not touched)."""
    copy = Participant()
    loaded = record.__dict__
    for key in _PARTICIPANT_ATTRIBUTES:
        if key in loaded:
            set_committed_value(copy, key, loaded[key])
    set_committed_value(copy, "lock_version", version)
    make_transient_to_detached(copy)
    return copy


@cache
def _insert_statement(table_name: str) -> tuple[Insert, tuple[str, ...]]:
    """The INSERT of a table's rows (one object, so its compiled form is cached) and the
    columns it sets: all but the generated ``id``."""
    table = Base.metadata.tables[table_name]
    return insert(table), tuple(c.key for c in table.columns if c.key != "id")


@cache
def _deferred(model: type[Base]) -> tuple[str, ...]:
    """The columns of ``model`` that queries leave out unless asked (the trajectories)."""
    return tuple(attribute.key for attribute in inspect(model).column_attrs if attribute.deferred)


def insert_new(session: Session, record: Demonstration | SessionEvent) -> None:
    """INSERT a new ``record`` as one Core statement and give it its id.

    ``record`` stays out of ``session`` and ends detached as a query loads it, as the records
    cache keeps its objects: every column loaded but the deferred ones (a throw's trajectory,
    about 15 KiB of Python floats, which no session read needs). The ORM's flush of one object
    costs twice the statement.
    """
    statement, keys = _insert_statement(record.__tablename__)
    values = {key: getattr(record, key) for key in keys}
    result = session.connection().execute(statement, values)
    loaded = record.__dict__
    for key, value in values.items():
        if key not in loaded:
            set_committed_value(record, key, value)
    for key in _deferred(type(record)):
        del loaded[key]  # unloaded, as in a query's row: make_transient_to_detached expires it
    primary_key = result.inserted_primary_key
    if primary_key is None:
        raise RuntimeError(f"the database returned no id for the new {record.__tablename__} row")
    set_committed_value(record, "id", int(primary_key[0]))
    make_transient_to_detached(record)


def demonstrations(session: Session, participant_id: int) -> Sequence[Demonstration]:
    """The participant's demonstrations (voided ones included) in the order they were made."""
    query = select(Demonstration).where(Demonstration.participant_id == participant_id)
    return session.scalars(query.order_by(Demonstration.id)).all()


def demonstrations_of(session: Session, participant_ids: Sequence[int]) -> list[Demonstration]:
    """The demonstrations of the participants ``participant_ids`` (voided ones included), in
    the order they were made."""
    return _rows_of(session, Demonstration, participant_ids)


def events_of(session: Session, participant_ids: Sequence[int]) -> list[SessionEvent]:
    """The session events of the participants ``participant_ids``, in order."""
    return _rows_of(session, SessionEvent, participant_ids)


def answered_among(session: Session, participant_ids: Sequence[int]) -> set[int]:
    """Which of the participants ``participant_ids`` submitted the questionnaire."""
    key = QuestionnaireResponse.participant_id
    return {
        int(pid)
        for chunk in _chunks(participant_ids)
        for pid in session.scalars(select(key).where(key.in_(chunk)))
    }


def _rows_of(session: Session, model: type[RowT], participant_ids: Sequence[int]) -> list[RowT]:
    rows = [
        row
        for chunk in _chunks(participant_ids)
        for row in session.scalars(select(model).where(model.participant_id.in_(chunk)))
    ]
    return sorted(rows, key=lambda row: row.id)


def _chunks(ids: Sequence[int]) -> list[Sequence[int]]:
    """``ids`` in slices short enough for one ``IN (...)`` on every backend."""
    return [ids[start : start + _IN_CHUNK] for start in range(0, len(ids), _IN_CHUNK)]


def demonstration_joints(session: Session, demonstration_id: int) -> list[list[float]] | None:
    """A demonstration's joint trajectory (a deferred column, so read on its own)."""
    query = select(Demonstration.joints).where(Demonstration.id == demonstration_id)
    joints: list[list[float]] | None = session.scalar(query)
    return joints


def study_demonstrations(session: Session, study_id: int) -> Sequence[Demonstration]:
    """Every demonstration of the study's participants, in the order they were made."""
    query = (
        select(Demonstration)
        .options(undefer(Demonstration.joints), undefer(Demonstration.hand_poses))
        .join(Participant, Participant.id == Demonstration.participant_id)
        .where(Participant.study_id == study_id)
        .order_by(Demonstration.id)
    )
    return session.scalars(query).all()


def events(session: Session, participant_id: int) -> Sequence[SessionEvent]:
    """The participant's session events in order."""
    query = select(SessionEvent).where(SessionEvent.participant_id == participant_id)
    return session.scalars(query.order_by(SessionEvent.id)).all()


def study_events(session: Session, study_id: int) -> Sequence[SessionEvent]:
    """Every session event of the study's participants, in order."""
    query = (
        select(SessionEvent)
        .join(Participant, Participant.id == SessionEvent.participant_id)
        .where(Participant.study_id == study_id)
        .order_by(SessionEvent.id)
    )
    return session.scalars(query).all()


def questionnaire_response(session: Session, participant_id: int) -> QuestionnaireResponse | None:
    """The participant's questionnaire submission, if any."""
    return session.get(QuestionnaireResponse, participant_id)


def demographics(session: Session, participant_id: int) -> Demographics | None:
    """The participant's demographics, if recorded."""
    return session.get(Demographics, participant_id)


def study_demographics(session: Session, study_id: int) -> Sequence[Demographics]:
    """The demographics recorded for the study's participants."""
    query = (
        select(Demographics)
        .join(Participant, Participant.id == Demographics.participant_id)
        .where(Participant.study_id == study_id)
    )
    return session.scalars(query).all()


def user_by_name(session: Session, username: str) -> User | None:
    """The account called ``username``."""
    return session.scalars(select(User).where(User.username == username)).first()


def user_count(session: Session) -> int:
    """How many accounts exist."""
    return int(session.scalar(select(func.count()).select_from(User)) or 0)


def token_by_sha256(session: Session, digest: str) -> ApiToken | None:
    """The API token whose sha256 is ``digest``."""
    return session.scalars(select(ApiToken).where(ApiToken.token_sha256 == digest)).first()
