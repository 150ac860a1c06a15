"""Erasure: a participant's data deleted on their request, with an audit that it happened.

The design and its trade-offs: ``docs/design/services-erasure.md``.
"""

from __future__ import annotations

import getpass
from dataclasses import dataclass

from sqlalchemy.orm import Session

from demoshape.services.context import ServiceContext
from demoshape.services.lookups import find_participant, find_study
from demoshape.store import erasure as store
from demoshape.store import scrub as files
from demoshape.store.accounts import token_digest
from demoshape.store.database import sqlite_file
from demoshape.store.models import Erasure
from demoshape.study.errors import InvalidInputError, NotFoundError

MAX_REASON = 1000
ENVIRONMENT_TOKEN = "the server's DEMOSHAPE_API_TOKEN"


SQLITE_READER = (
    "the SQLite write-ahead log and the database file's old pages, while a connection that "
    "began reading before the erasure (a backup, an export, a sqlite3 shell) stays open: end "
    "it, then scrub again"
)
POSTGRES_TABLES = (
    "the PostgreSQL table and index files (deleted rows stay on their pages until reused): "
    "scrub with vacuum to rewrite them"
)
POSTGRES_OLD_FILES = (
    "the PostgreSQL tables' old files until the server's next checkpoint (this user may not "
    "run CHECKPOINT)"
)
POSTGRES_WAL = (
    "PostgreSQL's pg_wal segments, until the server recycles them and new WAL overwrites "
    "them, and any WAL archive, replica or base backup: out of the app's reach"
)


@dataclass(frozen=True)
class Scrub:
    """What an erasure's traces left in the database's files: ``scrubbed`` when none of the
    files holds them any more; ``remains`` says, in words, where they still may be."""

    scrubbed: bool
    remains: tuple[str, ...]


@dataclass(frozen=True)
class Erased:
    """The erasure's audit row and what the scrub after it left."""

    audit: Erasure
    scrub: Scrub


def erase(
    context: ServiceContext,
    participant_id: int,
    reason: str,
    erased_by: str,
    vacuum: bool = False,
) -> Erased:
    """Delete the participant and all their data, record the erasure (nothing personal), then
    :func:`scrub` the files (rewriting PostgreSQL's tables when ``vacuum``).

    The participant's row is held first, so a throw racing the erasure either commits before
    it (and is deleted with the rest) or finds no participant (404).
    """
    reason = reason.strip()
    if not reason:
        raise InvalidInputError("reason", "an erasure needs a reason")
    if len(reason) > MAX_REASON:
        raise InvalidInputError("reason", f"a reason has at most {MAX_REASON} characters")
    with context.database.writing() as session:
        participant = find_participant(session, participant_id, lock=True)
        study_id = participant.study_id
        find_study(session, study_id, lock=True)
        issued = store.highest_ordinal(session, study_id)
        ids_issued = store.highest_participant_id(session)
        store.delete_participant_rows(session, participant_id)
        audit = Erasure(
            study_id=study_id,
            ordinals_issued=issued,
            participant_ids_issued=ids_issued,
            erased_at=context.clock(),
            erased_by=erased_by,
            reason=reason,
        )
        session.add(audit)
        session.flush()
    context.records.forget(participant_id)
    return Erased(audit, scrub(context, vacuum))


def scrub(context: ServiceContext, vacuum: bool = True) -> Scrub:
    """Remove what deleted rows left in the database's files, as far as the app can.

    SQLite: the WAL is checkpointed and truncated (waiting up to ``SCRUB_WAIT_S`` for its
    readers). PostgreSQL: with ``vacuum``, ``VACUUM (FULL)`` of the erased tables and a
    ``CHECKPOINT``; ``pg_wal`` is never scrubbed, so ``scrubbed`` is false there.
    """
    database_file = sqlite_file(context.database.url)
    if context.embedded:
        if database_file is None or files.truncate_wal(database_file):
            return Scrub(True, ())
        return Scrub(False, (SQLITE_READER,))
    if not vacuum:
        return Scrub(False, (POSTGRES_TABLES, POSTGRES_WAL))
    checkpointed = files.vacuum_full(context.database.write_engine, store.ERASED_TABLES)
    return Scrub(False, (POSTGRES_WAL,) if checkpointed else (POSTGRES_OLD_FILES, POSTGRES_WAL))


def next_participant_id(context: ServiceContext, session: Session) -> int | None:
    """The id a new participant must take on SQLite, which would otherwise give an erased
    participant's id (the highest) again; ``None`` on PostgreSQL, whose sequence never does."""
    return store.highest_participant_id(session) + 1 if context.embedded else None


def erase_by_code(
    context: ServiceContext, code: str, reason: str, erased_by: str, vacuum: bool = False
) -> Erased:
    """:func:`erase` the participant with pseudonymous ``code`` (as the dashboard shows it)."""
    with context.database.reading() as session:
        participant_id = store.participant_id_by_code(session, code.strip())
    if participant_id is None:
        raise NotFoundError(f"there is no participant {code.strip()!r}")
    return erase(context, participant_id, reason, erased_by, vacuum)


def token_actor(context: ServiceContext, token: str) -> str:
    """Who an issued API token speaks for, as the audit records it: its name and user."""
    with context.database.reading() as session:
        owner = store.token_owner(session, token_digest(token))
    if owner is None:
        return "an unknown token"
    name, user = owner
    return f"token {name!r}" if user is None else f"token {name!r} of user {user!r}"


def command_line_actor() -> str:
    """Who runs the command line, as the audit records it: the system user."""
    return f"command line, system user {getpass.getuser()!r}"
