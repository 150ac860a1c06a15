"""``serve``: run the study server with uvicorn (the ``demoshape serve`` command)."""

from __future__ import annotations

import sys
from pathlib import Path

import uvicorn

from demoshape.settings import Settings
from demoshape.web.app import create_app
from demoshape.web.workers import serve_workers


def serve(
    host: str,
    port: int,
    ssl_certfile: Path | None = None,
    ssl_keyfile: Path | None = None,
    workers: int = 1,
) -> None:
    """Migrate the database named by ``DATABASE_URL`` and serve the API on ``host:port``.

    Start-up applies the migrations and creates the admin on first run (its password comes
    from ``DEMOSHAPE_ADMIN_PASSWORD`` or is generated and printed once). With a certificate
    and its key (PEM files) it serves HTTPS, and the responses carry HSTS. With ``workers``
    above 1 the start-up runs once and that many processes serve (:mod:`.workers`).
    """
    settings = Settings()
    scheme = "https" if ssl_certfile is not None else "http"
    print(f"demoshape: serving on {scheme}://{host}:{port} (API docs at /docs)", flush=True)
    if workers > 1:
        tls = None if ssl_certfile is None or ssl_keyfile is None else (ssl_certfile, ssl_keyfile)
        code = serve_workers(settings, host, port, workers, tls)
        if code:
            sys.exit(code)
        return
    app = create_app(settings)
    # asyncio's own loop, even where uvloop is installed: with the routes' work in worker
    # threads, uvloop measured no less CPU a request here.
    uvicorn.run(
        app,
        host=host,
        port=port,
        log_level="warning",
        access_log=False,
        loop="asyncio",
        ssl_certfile=ssl_certfile,
        ssl_keyfile=ssl_keyfile,
    )
