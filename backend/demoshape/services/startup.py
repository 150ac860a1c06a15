"""Start-up: migrate the database, create the admin on first run, make the planners ready."""

from __future__ import annotations

from dataclasses import dataclass

from demoshape.services import accounts, studies
from demoshape.services.context import ServiceContext
from demoshape.settings import Settings
from demoshape.store.migrate import upgrade


@dataclass(frozen=True)
class StartupReport:
    """What start-up did; ``admin_password`` is set only when it was generated now."""

    admin_username: str
    admin_password: str | None
    admin_created: bool
    planner_problems: list[str]


def prepare(settings: Settings, context: ServiceContext) -> StartupReport:
    """Apply the migrations, ensure the admin exists and every study's planner is on disk."""
    upgrade(settings.database_url)
    admin = accounts.ensure_admin(context, settings.admin_username, settings.admin_password)
    problems = studies.ensure_planners(context)
    return StartupReport(settings.admin_username, admin.generated_password, admin.created, problems)
