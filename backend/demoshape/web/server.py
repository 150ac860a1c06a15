"""``serve``: run the study server with uvicorn (the ``demoshape serve`` command)."""

from __future__ import annotations

import uvicorn

from demoshape.settings import Settings
from demoshape.store import accounts
from demoshape.store.database import Database
from demoshape.store.migrate import upgrade
from demoshape.web.app import create_app


def serve(host: str, port: int) -> None:
    """Migrate the database named by ``DATABASE_URL`` and serve the API on ``host:port``.

    Start-up applies the migrations and creates the admin on first run (its password comes
    from ``DEMOSHAPE_ADMIN_PASSWORD`` or is generated and printed once).
    """
    settings = Settings()
    app = create_app(settings)
    print(f"demoshape: serving on http://{host}:{port} (API docs at /docs)", flush=True)
    # asyncio's own loop, even where uvloop is installed: with the routes' work in worker
    # threads, uvloop measured no less CPU a request here.
    uvicorn.run(app, host=host, port=port, log_level="warning", access_log=False, loop="asyncio")


def create_token(name: str) -> str:
    """Issue a named API token on ``DATABASE_URL`` (migrating it first); returns its value."""
    settings = Settings()
    upgrade(settings.database_url)
    database = Database(settings.database_url)
    try:
        with database.writing() as session:
            return accounts.issue_token(session, name)
    finally:
        database.dispose()
