"""Apply the Alembic migrations: the wheel's copy, else the checkout's ``migrations/`` folder.

The scripts live once, at the top of the repository where alembic.ini points; a wheel carries a
copy inside this package (setup.py puts it there), an editable install reads the original.
A database at a migration this version does not know (written by a newer release) is refused
before anything is written: :func:`upgrade` raises :class:`SchemaTooNewError`.
"""

from __future__ import annotations

from functools import cache
from pathlib import Path

from alembic import command
from alembic.config import Config
from alembic.runtime.migration import MigrationContext
from alembic.script import ScriptDirectory

from demoshape.store.database import make_engine, sqlite_file

_PACKAGED = Path(__file__).resolve().parent / "migrations"
# backend/demoshape/store/migrate.py -> the repository root is three levels above ``store``.
_CHECKOUT = Path(__file__).resolve().parents[3] / "migrations"
MIGRATIONS_DIR = _PACKAGED if _PACKAGED.is_dir() else _CHECKOUT


def _script_location() -> str:
    if not MIGRATIONS_DIR.is_dir():
        raise RuntimeError(
            f"the migrations are missing: neither {_PACKAGED} (an installed wheel) nor "
            f"{_CHECKOUT} (a checkout) exists; reinstall demoshape"
        )
    return str(MIGRATIONS_DIR)


def alembic_config(url: str) -> Config:
    """An Alembic configuration for ``url`` that needs no alembic.ini."""
    config = Config()
    config.set_main_option("script_location", _script_location())
    config.set_main_option("sqlalchemy.url", url.replace("%", "%%"))
    return config


class SchemaTooNewError(ValueError):
    """The database is at a migration this version does not know: a newer release wrote it."""


def upgrade(url: str) -> None:
    """Bring the database at ``url`` to the newest migration; raises
    :class:`SchemaTooNewError`, writing nothing, when a newer release has migrated it."""
    refuse_newer(current_revisions(url))
    command.upgrade(alembic_config(url), "head")


def refuse_newer(current: frozenset[str]) -> None:
    """Raise :class:`SchemaTooNewError` when ``current`` holds a revision this version lacks."""
    unknown = sorted(revision for revision in current if not is_known(revision))
    if unknown:
        raise SchemaTooNewError(
            f"the database is at migration {', '.join(unknown)}, which this version of "
            "demoshape does not know (a newer release migrated it): run that release, or "
            "restore a backup taken before the upgrade with 'demoshape restore'"
        )


@cache
def _scripts() -> ScriptDirectory:
    # Read once: the migration scripts do not change while the process runs.
    return ScriptDirectory(_script_location())


def head_revisions() -> frozenset[str]:
    """The newest migrations' revisions."""
    return frozenset(_scripts().get_heads())


def is_known(revision: str) -> bool:
    """Whether ``revision`` is one of this version's migrations."""
    return revision in {script.revision for script in _scripts().walk_revisions()}


def current_revisions(url: str) -> frozenset[str]:
    """The migrations the database at ``url`` is at (none for a new or empty database)."""
    database = sqlite_file(url)
    if database is not None and not database.is_file():
        return frozenset()  # reading would create the file
    engine = make_engine(url, for_writes=False)
    try:
        with engine.connect() as connection:
            return frozenset(MigrationContext.configure(connection).get_current_heads())
    finally:
        engine.dispose()


def is_at_head(url: str) -> bool:
    """Whether the database at ``url`` has every migration applied."""
    return current_revisions(url) == head_revisions()
