"""PostgreSQL for the benchmarks: a throwaway cluster, and fresh databases on a server.

The cluster uses Debian's server programs (``/usr/lib/postgresql/*/bin``) with the default
durability settings (fsync and synchronous_commit on), run as the ``postgres`` user when
started as root, and is removed afterwards.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import tempfile
import time
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

from serving import free_port

PG_ROOT = Path("/usr/lib/postgresql")
PG_USER = "postgres"


def _as_postgres(command: list[str]) -> list[str]:
    return ["runuser", "-u", PG_USER, "--", *command] if os.geteuid() == 0 else command


@contextmanager
def postgres_cluster() -> Iterator[str]:
    """A new cluster on a free loopback port with the default durability; yields its URL."""
    found = sorted(PG_ROOT.glob("*/bin/initdb"), key=lambda p: int(p.parent.parent.name))
    if not found:
        raise SystemExit(
            f"no PostgreSQL server programs under {PG_ROOT} (apt-get install postgresql)"
        )
    programs = found[-1].parent
    root = Path(tempfile.mkdtemp(prefix="station-load-pg-"))
    if os.geteuid() == 0:
        shutil.chown(root, PG_USER, PG_USER)
    data, log, port = root / "data", root / "server.log", free_port()

    def run(*command: str) -> None:
        subprocess.run(_as_postgres(list(command)), check=True, capture_output=True, timeout=120)

    try:
        initdb = [f"--pgdata={data}", f"--username={PG_USER}", "--auth=trust", "--locale=C.UTF-8"]
        run(str(programs / "initdb"), *initdb)
        options = f"-p {port} -k {root} -c listen_addresses=127.0.0.1"
        run(str(programs / "pg_ctl"), f"--pgdata={data}", f"--log={log}", f"-o{options}", "start")
        try:
            yield f"postgresql+psycopg://{PG_USER}@127.0.0.1:{port}/postgres"
        finally:
            run(str(programs / "pg_ctl"), f"--pgdata={data}", "--mode=fast", "stop")
    finally:
        shutil.rmtree(root, ignore_errors=True)


@contextmanager
def fresh_database(server_url: str) -> Iterator[str]:
    """A new database on the PostgreSQL server at ``server_url``, dropped afterwards."""
    import psycopg
    from sqlalchemy.engine import make_url

    url = make_url(server_url)
    libpq = url.set(drivername="postgresql").render_as_string(hide_password=False)
    name = f"station_load_{os.getpid()}_{time.monotonic_ns()}"
    with psycopg.connect(libpq, autocommit=True) as connection:
        connection.execute(f'CREATE DATABASE "{name}" TEMPLATE template0')
    try:
        yield url.set(drivername="postgresql+psycopg", database=name).render_as_string(
            hide_password=False
        )
    finally:
        with psycopg.connect(libpq, autocommit=True) as connection:
            connection.execute(f'DROP DATABASE "{name}" WITH (FORCE)')
