"""Apply the Alembic migrations in the repository's ``migrations/`` folder."""

from __future__ import annotations

from functools import cache
from pathlib import Path

from alembic import command
from alembic.config import Config
from alembic.runtime.migration import MigrationContext
from alembic.script import ScriptDirectory

from demoshape.store.database import make_engine

MIGRATIONS_DIR = Path(__file__).resolve().parents[3] / "migrations"


def alembic_config(url: str) -> Config:
    """An Alembic configuration for ``url`` that needs no alembic.ini."""
    config = Config()
    config.set_main_option("script_location", str(MIGRATIONS_DIR))
    config.set_main_option("sqlalchemy.url", url.replace("%", "%%"))
    return config


def upgrade(url: str) -> None:
    """Bring the database at ``url`` to the newest migration."""
    command.upgrade(alembic_config(url), "head")


@cache
def _scripts() -> ScriptDirectory:
    # Read once: the migration scripts do not change while the process runs.
    return ScriptDirectory(str(MIGRATIONS_DIR))


def head_revisions() -> frozenset[str]:
    """The newest migrations' revisions."""
    return frozenset(_scripts().get_heads())


def is_known(revision: str) -> bool:
    """Whether ``revision`` is one of this version's migrations."""
    return revision in {script.revision for script in _scripts().walk_revisions()}


def is_at_head(url: str) -> bool:
    """Whether the database at ``url`` has every migration applied."""
    engine = make_engine(url, for_writes=False)
    try:
        with engine.connect() as connection:
            current = frozenset(MigrationContext.configure(connection).get_current_heads())
    finally:
        engine.dispose()
    return current == head_revisions()
