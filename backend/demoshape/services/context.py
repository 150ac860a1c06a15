"""What every use case works with: the database, the data folder, the clock and the caches.

This is the composition root: the one place the database engine is built
(:func:`open_context`, and the server's app factory through it), so the web, the 3D page and
the command line never import the store. A context lives as long as its process; its caches
are per process and validated against the database (see :mod:`records_cache`).
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from contextlib import contextmanager
from datetime import datetime
from pathlib import Path

from demoshape.planning.base import Planner
from demoshape.services.backups import migrate
from demoshape.services.login_limits import DatabaseLoginLimiter, Limiter, LoginLimiter
from demoshape.services.password_checks import PasswordChecks
from demoshape.services.planner_solves import PlannerSolver, status_of
from demoshape.services.planners import PlannerCache
from demoshape.services.records_cache import RecordsCache
from demoshape.services.revocations import Revocations
from demoshape.settings import Settings
from demoshape.station.desk import LocalDesk, RobotDesk
from demoshape.store import planner_solves
from demoshape.store.checkpoint import WalCheckpointer
from demoshape.store.database import Database, private_dir, sqlite_file
from demoshape.store.models import Participant, ProtocolVersion
from demoshape.store.passwords import Cost, PasswordHashing
from demoshape.store.types import utc_now
from demoshape.study.planner_state import PlannerStatus
from demoshape.study.protocol import Protocol
from demoshape.study.text import STORED


class ServiceContext:
    """A database, a data folder, a clock and the password hashing, with the parsed
    protocols, the loaded planners, the participants' cached records, the failed logins'
    rate limit, the logins' password checks, the revocations' signal and the desk of the
    station's robot.

    ``background_solves`` (the server's app sets it) leaves an exact policy too large for a
    request to :attr:`solver`; without it (commands) a study's creation solves it at once.
    """

    def __init__(
        self,
        database: Database,
        data_dir: Path,
        clock: Callable[[], datetime] = utc_now,
        password_cost: Cost = "owasp",
    ) -> None:
        self.database = database
        self.data_dir = Path(data_dir)
        private_dir(self.data_dir)  # its planners, models and SQLite file: the owner's only
        self.clock = clock
        self.passwords = PasswordHashing(password_cost)
        self.solver = PlannerSolver(database, self.data_dir / "cache", clock)
        self.planners = PlannerCache(self.data_dir, self.policy_status)
        self.background_solves = False
        self.records = RecordsCache()
        self.revocations = Revocations()
        # One process serves SQLite; several may serve PostgreSQL and must count the same.
        self.login_limiter: Limiter = (
            LoginLimiter() if database.embedded else DatabaseLoginLimiter(database, clock)
        )
        self.password_checks = PasswordChecks()
        # The server's app gives it a desk that attaches robots (or reaches its parent's).
        self.robot: RobotDesk = LocalDesk(None)
        self._protocols: dict[str, Protocol] = {}
        self._protocol_by_id: dict[int, Protocol] = {}

    @property
    def embedded(self) -> bool:
        """Whether the database is an embedded SQLite file (no network round trips)."""
        return self.database.embedded

    @property
    def dialect(self) -> str:
        """The database's SQL dialect: ``sqlite`` or ``postgresql``."""
        return str(self.database.read_engine.dialect.name)

    def protocol_of(self, version: ProtocolVersion) -> Protocol:
        """The parsed protocol of a stored version (parsed once per checksum)."""
        protocol = self._protocols.get(version.checksum)
        if protocol is None:
            protocol = Protocol.model_validate(version.body, context=STORED)
            self._protocols[version.checksum] = protocol
        return protocol

    def protocol_of_participant(self, participant: Participant) -> Protocol:
        """The protocol ``participant`` was enrolled under (looked up once per version id)."""
        protocol = self._protocol_by_id.get(participant.protocol_version_id)
        if protocol is None:
            protocol = self.protocol_of(participant.protocol)
            self._protocol_by_id[participant.protocol_version_id] = protocol
        return protocol

    def policy_status(self, policy: str) -> PlannerStatus | None:
        """What the row of the exact policy ``policy`` says (None: it has no row)."""
        with self.database.reading() as session:
            row = planner_solves.row_of(session, policy)
        return None if row is None else status_of(row)

    def active_planner(self, protocol: Protocol) -> Planner | None:
        """The protocol's loaded planner, when it has an active condition to plan for."""
        return self.planners.get(protocol) if "active" in protocol.conditions else None

    def wal_checkpointer(self) -> WalCheckpointer | None:
        """A background checkpointer for an SQLite file, not yet started (else ``None``)."""
        database_file = sqlite_file(self.database.url)
        return None if database_file is None else WalCheckpointer(database_file)

    def dispose(self) -> None:
        """Close the database's connections."""
        self.database.dispose()


def context_at(
    url: str, data_dir: Path, synchronous: str = "NORMAL", password_cost: Cost = "owasp"
) -> ServiceContext:
    """A context on the database at ``url`` and the data folder (not migrated)."""
    return ServiceContext(Database(url, synchronous), data_dir, password_cost=password_cost)


def context_for(settings: Settings) -> ServiceContext:
    """A context on ``settings``' database and data folder (not migrated: see start-up)."""
    return context_at(
        settings.database_url,
        settings.data_dir,
        settings.sqlite_synchronous,
        settings.password_hash_cost,
    )


@contextmanager
def open_context(settings: Settings | None = None) -> Iterator[ServiceContext]:
    """A context on ``DATABASE_URL`` and the data folder, migrating the database first (after
    a backup, as the server does); for commands run next to the server."""
    settings = settings or Settings()
    migrate(settings)
    context = context_for(settings)
    try:
        yield context
    finally:
        context.dispose()
