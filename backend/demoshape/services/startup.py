"""Start-up: migrate (after a backup), create the admin, make the planners ready.

Start-up: migrate the database (after backing it up), create the admin on first run, make
the planners ready, and say whether several server processes may serve the settings' database.
"""

from __future__ import annotations

import sys
from dataclasses import dataclass

from demoshape.services import accounts, backups, studies
from demoshape.services.backups import MigrationReport
from demoshape.services.context import ServiceContext
from demoshape.settings import Settings
from demoshape.store.database import is_sqlite


@dataclass(frozen=True)
class StartupReport:
    """What start-up did; ``admin_password`` is set only when it was generated now, and
    ``admin_password_ignored`` when ``DEMOSHAPE_ADMIN_PASSWORD`` is not the admin's password."""

    admin_username: str
    admin_password: str | None
    admin_created: bool
    planner_problems: list[str]
    migration: MigrationReport
    admin_password_ignored: bool = False


def prepare(settings: Settings, context: ServiceContext) -> StartupReport:
    """Apply the migrations (a backup first), ensure the admin exists and every study's
    planner is on disk.

    An ``DEMOSHAPE_ADMIN_PASSWORD`` set on a later run is checked against the admin's stored
    hash (one hash at start-up): it is used only on the first run, so a change is reported.
    """
    migration = backups.migrate(settings, context.clock)
    name, password = settings.admin_username, settings.admin_password
    admin = accounts.ensure_admin(context, name, password)
    ignored = (
        password is not None
        and not admin.created
        and not accounts.password_is(context, name, password)
    )
    problems = studies.ensure_planners(context)
    return StartupReport(
        name, admin.generated_password, admin.created, problems, migration, ignored
    )


def workers_refusal(settings: Settings, workers: int, platform: str = sys.platform) -> str | None:
    """Why ``workers`` server processes cannot serve ``settings``, or ``None`` if they can.

    Several workers need PostgreSQL (on SQLite they would queue on the file's lock) and
    Linux (each worker dies with its parent through ``prctl``).
    """
    if workers < 1:
        return "--workers must be at least 1"
    if workers == 1:
        return None
    if is_sqlite(settings.database_url):
        return "--workers above 1 needs PostgreSQL: DATABASE_URL names a SQLite database"
    if platform != "linux":
        return f"--workers above 1 needs Linux (this is {platform})"
    return None
