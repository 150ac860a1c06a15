"""Health, polled by Docker every few seconds: the database, its migrations, planner files.

``ok`` when every check passes. ``unavailable`` when the database does not answer or its
schema is not at the newest migration: no request can be trusted. ``degraded`` when a study's
planner file is missing (that study's active blocks answer 503 until it is back) or its
solve off the request path failed (they answer 409 with the reason). A policy being solved
is no failure: the check names its studies.

A poll costs three small queries and a ``stat`` per study: nothing is solved, hashed or
loaded, and the file each protocol needs is worked out once per protocol checksum.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Literal

from sqlalchemy import text
from sqlalchemy.exc import DBAPIError, SQLAlchemyError
from sqlalchemy.orm import Session

from demoshape.services import planners
from demoshape.services.context import ServiceContext
from demoshape.store import planner_solves
from demoshape.store import repositories as repo
from demoshape.store.migrate import head_revisions
from demoshape.store.models import ProtocolVersion

Status = Literal["ok", "degraded", "unavailable"]


@dataclass(frozen=True)
class Check:
    """One check: whether it passed, and what was found."""

    ok: bool
    detail: str


@dataclass(frozen=True)
class Health:
    """The server's health; ``failed`` names the checks that did not pass."""

    status: Status
    database: str
    checks: dict[str, Check]
    failed: list[str]


class HealthChecks:
    """The checks over a context, with each protocol's planner file remembered."""

    def __init__(self, context: ServiceContext) -> None:
        self.context = context
        self._files: dict[str, Path | None] = {}

    def run(self) -> Health:
        """Check the database, then (when it is at head) the studies' planner files."""
        dialect = self.context.dialect
        checks: dict[str, Check] = {}
        try:
            with self.context.database.reading() as session:
                session.connection()  # connects: a failure so far is the database's
                checks["database"] = Check(ok=True, detail=f"{dialect} answers")
                checks["migrations"] = _migrations(session)
                if checks["migrations"].ok:
                    checks["planners"] = self._planners(session)
        except SQLAlchemyError as exc:
            checks["database"] = Check(ok=False, detail=_first_line(exc))
        failed = [name for name, check in checks.items() if not check.ok]
        if "database" in failed or "migrations" in failed:
            status: Status = "unavailable"
        else:
            status = "degraded" if failed else "ok"
        return Health(status=status, database=dialect, checks=checks, failed=failed)

    def _planners(self, session: Session) -> Check:
        missing, solving = [], []
        policies = planner_solves.every_row(session)
        for study_id, version_id, checksum in repo.latest_protocol_keys(session):
            path = self._file(session, version_id, checksum)
            row = None if path is None else policies.get(path.stem)
            if row is not None and row.state == planner_solves.SOLVING:
                solving.append(str(study_id))
            elif row is not None and row.state == planner_solves.FAILED:
                missing.append(f"study {study_id}: its exact policy's solve failed: {row.detail}")
            elif path is not None and not path.is_file():
                missing.append(f"study {study_id}: {path} is missing")
        if missing:
            return Check(ok=False, detail="; ".join(missing))
        if solving:
            return Check(
                ok=True, detail=f"exact policy being solved for studies {', '.join(solving)}"
            )
        return Check(ok=True, detail="every study's planner is on disk")

    def _file(self, session: Session, version_id: int, checksum: str) -> Path | None:
        if checksum not in self._files:
            version = session.get_one(ProtocolVersion, version_id)
            protocol = self.context.protocol_of(version)
            self._files[checksum] = planners.planner_file(self.context.data_dir, protocol)
        return self._files[checksum]


def _migrations(session: Session) -> Check:
    # A plain query: Alembic's MigrationContext would inspect the schema first, at every poll.
    try:
        current = frozenset(session.scalars(text("SELECT version_num FROM alembic_version")))
    except DBAPIError:  # no such table: never migrated
        current = frozenset()
    heads = head_revisions()
    if current == heads:
        return Check(ok=True, detail=f"at {', '.join(sorted(heads))}")
    at = ", ".join(sorted(current)) or "no migration"
    return Check(ok=False, detail=f"at {at}, the newest is {', '.join(sorted(heads))}")


def _first_line(exc: SQLAlchemyError) -> str:
    # The driver's message without SQLAlchemy's statement and parameters.
    cause = getattr(exc, "orig", None) or exc
    lines = str(cause).strip().splitlines()
    return f"{type(cause).__name__}: {lines[0] if lines else 'no message'}"
