"""Health, polled by Docker every few seconds: the database, migrations, files, storage.

Health, polled by Docker every few seconds: the database, its migrations, planner files,
and what keeps the data (disk, WAL checkpoints, backups: :mod:`.storage_health`).

``ok`` when every check passes. ``unavailable`` when the database does not answer, cannot be
written, is malformed or its schema is not at the newest migration: no request can be trusted.
``degraded`` when a study's planner file is missing (that study's active blocks answer 503 until
it is back) or its solve off the request path failed (they answer 409 with the reason); a policy
being solved is no failure: the check names its studies. ``warning`` when everything is still
stored but needs a look (low disk, failing checkpoints or backups); it answers 200, so a
container is not restarted for it.

A poll costs three small queries, a ``stat`` per study and a few more (disk, WAL, backups):
nothing is solved, hashed or loaded, and the file each protocol needs is worked out once per
protocol checksum.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Literal

from sqlalchemy import text
from sqlalchemy.exc import DBAPIError, SQLAlchemyError
from sqlalchemy.orm import Session

from demoshape.services import planners, storage_health
from demoshape.services.context import ServiceContext
from demoshape.services.storage_health import Check, StorageWatch
from demoshape.store import planner_solves
from demoshape.store import repositories as repo
from demoshape.store.backup_files import BackupFile
from demoshape.store.migrate import head_revisions
from demoshape.store.models import ProtocolVersion

Status = Literal["ok", "warning", "degraded", "unavailable"]
SERVING: frozenset[Status] = frozenset({"ok", "warning"})
"""The statuses under which the server stores everything it is sent (HTTP 200)."""


@dataclass(frozen=True)
class Health:
    """The server's health; ``failed`` names the checks that did not pass, ``backups`` lists
    the server's own backups."""

    status: Status
    database: str
    checks: dict[str, Check]
    failed: list[str]
    backups: list[BackupFile]


def status_of(checks: dict[str, Check]) -> Status:
    """The worst failed check's status: critical ones make the server unavailable."""
    severities = {check.severity for check in checks.values() if not check.ok}
    if "critical" in severities:
        return "unavailable"
    if "degraded" in severities:
        return "degraded"
    return "warning" if severities else "ok"


class HealthChecks:
    """The checks over a context and what keeps its data, with each protocol's planner file
    remembered."""

    def __init__(self, context: ServiceContext, storage: StorageWatch) -> None:
        self.context = context
        self.storage = storage
        self._files: dict[str, Path | None] = {}
        self._corruption_logged = False

    def run(self) -> Health:
        """Check the database, then (when it is at head) the studies' planner files, then the
        disk, the checkpoints and the backups."""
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
        found = storage_health.backups_listed(self.storage)
        checks.update(self._storage(checks["database"], found))
        self._log_corruption(checks["database"], found)
        failed = [name for name, check in checks.items() if not check.ok]
        return Health(status_of(checks), dialect, checks, failed, found)

    def _storage(self, database: Check, found: list[BackupFile]) -> dict[str, Check]:
        watch = self.storage
        checks = {"disk": storage_health.disk_check(watch)}
        state = None if watch.checkpoint is None else watch.checkpoint()
        if state is not None and watch.database_file is not None:
            wal = storage_health.wal_bytes(watch.database_file)
            checks["checkpoint"] = storage_health.checkpoint_check(state, wal)
        schedule = None if watch.schedule is None else watch.schedule()
        malformed = self.context.database.malformed
        corrupt = storage_health.corruption_check(malformed, state, schedule)
        if corrupt is not None and database.ok:
            checks["database"] = corrupt
        checks["backups"] = storage_health.backups_check(watch, found, self.context.clock())
        return checks

    def _log_corruption(self, database: Check, found: list[BackupFile]) -> None:
        malformed = not database.ok and "malformed" in database.detail
        if malformed and not self._corruption_logged:
            storage_health.log_corruption(database.detail, found)
        self._corruption_logged = malformed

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
            return Check(ok=False, detail="; ".join(missing), severity="degraded")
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
