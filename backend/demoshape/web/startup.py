"""Start-up: migrate the database, create the admin on first run, make the planners ready."""

from __future__ import annotations

from dataclasses import dataclass

from demoshape.settings import Settings
from demoshape.store import accounts
from demoshape.store.migrate import upgrade
from demoshape.study.service import StudyService


@dataclass(frozen=True)
class StartupReport:
    """What start-up did; ``admin_password`` is set only when it was generated now."""

    admin_username: str
    admin_password: str | None
    admin_created: bool
    planner_problems: list[str]


def prepare(settings: Settings, service: StudyService) -> StartupReport:
    """Apply the migrations, ensure the admin exists and every study's planner is on disk."""
    upgrade(settings.database_url)
    with service.database.writing() as session:
        admin = accounts.ensure_admin(session, settings.admin_username, settings.admin_password)
    studies = service.ensure_planners()
    return StartupReport(settings.admin_username, admin.generated_password, admin.created, studies)
