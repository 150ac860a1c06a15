"""A PostgreSQL server for the tests: ``DEMOSHAPE_TEST_POSTGRES_URL``, or a throwaway cluster.

Without a reachable ``DEMOSHAPE_TEST_POSTGRES_URL`` (a superuser's URL, e.g.
``postgresql://postgres@127.0.0.1:5432/postgres``), :func:`postgres_server` starts a cluster of its
own with Debian's ``initdb``/``pg_ctl`` (``/usr/lib/postgresql/*/bin``, ``make postgres`` installs
them): in a temporary directory, listening on 127.0.0.1 on a free port with its socket in that
directory, trust authentication, and no fsync (a test cluster need not survive a power cut); the
benchmarks ask for the default durability instead (``durable``). As root it runs as the ``postgres``
user, since ``initdb`` refuses root. It is stopped and removed when the block ends; a cluster left
behind by a test process that was killed is stopped and removed by the next one. Each test database
is created from ``template0`` and dropped (connections and all) afterwards.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import tempfile
import uuid
import warnings
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

import psycopg
from psycopg import sql
from sqlalchemy.engine import URL, make_url

from demoshape.store.migrate import upgrade
from support.ports import free_port

URL_VARIABLE = "DEMOSHAPE_TEST_POSTGRES_URL"
INSTALL_ROOT = Path("/usr/lib/postgresql")
SYSTEM_USER = "postgres"
DIR_PREFIX = "demoshape-pg-"
OWNER_FILE = "owner.pid"
START_ATTEMPTS = 3
LISTEN_OPTIONS = "-c listen_addresses=127.0.0.1"
TEST_OPTIONS = (
    "-c fsync=off -c synchronous_commit=off -c full_page_writes=off -c max_connections=200"
)


class PostgresUnavailableError(RuntimeError):
    """No PostgreSQL server could be reached or started."""


class PostgresServer:
    """A server reachable as a superuser at ``admin_url``; makes and drops test databases."""

    def __init__(self, admin_url: str) -> None:
        self.admin_url = admin_url
        self._template: str | None = None

    def _admin(self) -> psycopg.Connection[tuple[object, ...]]:
        return psycopg.connect(_libpq(make_url(self.admin_url)), autocommit=True)

    def _url(self, name: str) -> str:
        url = make_url(self.admin_url).set(drivername="postgresql+psycopg", database=name)
        return url.render_as_string(hide_password=False)

    def _create(self, template: str) -> str:
        name = f"demoshape_test_{uuid.uuid4().hex[:16]}"
        with self._admin() as connection:
            connection.execute(
                sql.SQL("CREATE DATABASE {} TEMPLATE {} ENCODING 'UTF8'").format(
                    sql.Identifier(name), sql.Identifier(template)
                )
            )
        return name

    def _drop(self, name: str) -> None:
        with self._admin() as connection:
            connection.execute(
                sql.SQL("DROP DATABASE {} WITH (FORCE)").format(sql.Identifier(name))
            )

    @contextmanager
    def database(self) -> Iterator[str]:
        """A new empty database's SQLAlchemy URL (``postgresql+psycopg``), dropped afterwards."""
        name = self._create("template0")
        try:
            yield self._url(name)
        finally:
            self._drop(name)

    @contextmanager
    def migrated_database(self) -> Iterator[str]:
        """A new database at the newest migration, dropped afterwards: a copy of a template that
        the real migrations brought there once, on first use (a copy takes a tenth of the time
        the migrations take)."""
        if self._template is None:
            template = self._create("template0")
            upgrade(self._url(template))
            self._template = template
        name = self._create(self._template)
        try:
            yield self._url(name)
        finally:
            self._drop(name)

    def drop_template(self) -> None:
        """Drop the migrated template, if one was made."""
        if self._template is not None:
            self._drop(self._template)
            self._template = None


def _libpq(url: URL) -> str:
    """``url`` as a libpq connection URI (no SQLAlchemy driver name)."""
    return url.set(drivername="postgresql").render_as_string(hide_password=False)


def reachable(url: str) -> bool:
    """Whether a PostgreSQL server answers at ``url`` within a few seconds."""
    try:
        with psycopg.connect(_libpq(make_url(url)), connect_timeout=3):
            return True
    except psycopg.Error:
        return False


def bin_dir() -> Path:
    """The newest installed PostgreSQL's program directory."""
    found = sorted(
        (path.parent for path in INSTALL_ROOT.glob("*/bin/initdb")),
        key=lambda path: int(path.parent.name) if path.parent.name.isdigit() else 0,
    )
    if not found:
        raise PostgresUnavailableError(
            f"no PostgreSQL server programs under {INSTALL_ROOT}/*/bin: run `make postgres` "
            f"(apt-get install postgresql) or set {URL_VARIABLE}"
        )
    return found[-1]


def _as_server_user(command: list[str]) -> list[str]:
    """``command`` run as the ``postgres`` user when we are root (``initdb`` refuses root)."""
    if os.geteuid() != 0:
        return command
    return ["runuser", "-u", SYSTEM_USER, "--", *command]


def _run(command: list[str], what: str, log: Path | None = None) -> None:
    result = subprocess.run(
        _as_server_user(command), capture_output=True, text=True, timeout=120, check=False
    )
    if result.returncode != 0:
        server_log = log.read_text(errors="replace") if log is not None and log.exists() else ""
        raise PostgresUnavailableError(
            f"{what} failed (exit {result.returncode}): {result.stdout}{result.stderr}{server_log}"
        )


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # alive, another user's
        return True
    return True


def remove_abandoned(programs: Path) -> None:
    """Stop and delete the clusters whose test process no longer runs."""
    for root in Path(tempfile.gettempdir()).glob(f"{DIR_PREFIX}*"):
        owner = root / OWNER_FILE
        pid = owner.read_text().strip() if owner.is_file() else ""
        if not pid.isdigit() or _alive(int(pid)):
            continue  # in use, or still being made
        if (root / "data" / "postmaster.pid").exists():
            # Not checked: the server may have died with its test process.
            subprocess.run(
                _as_server_user(
                    [
                        str(programs / "pg_ctl"),
                        f"--pgdata={root / 'data'}",
                        "--mode=immediate",
                        "stop",
                    ]
                ),
                capture_output=True,
                timeout=120,
                check=False,
            )
        shutil.rmtree(root, ignore_errors=True)


def _owned_temp_dir() -> Path:
    """A temporary directory the server's user owns, marked with this process's id."""
    root = Path(tempfile.mkdtemp(prefix=DIR_PREFIX))
    (root / OWNER_FILE).write_text(str(os.getpid()))
    if os.geteuid() == 0:
        try:
            shutil.chown(root, SYSTEM_USER, SYSTEM_USER)
        except LookupError as exc:
            root.rmdir()
            raise PostgresUnavailableError(
                f"no '{SYSTEM_USER}' system user to run the server as (Debian's postgresql "
                "package creates it: run `make postgres`)"
            ) from exc
    return root


@contextmanager
def throwaway_cluster(*, durable: bool = False) -> Iterator[PostgresServer]:
    """A new cluster on a free loopback port, stopped and deleted when the block ends.

    ``durable`` keeps PostgreSQL's default durability and connection settings (fsync and
    synchronous_commit on), as a deployment runs it: what a benchmark measures.
    """
    programs = bin_dir()
    remove_abandoned(programs)
    root = _owned_temp_dir()
    data, log = root / "data", root / "server.log"
    try:
        _run(
            [
                str(programs / "initdb"),
                f"--pgdata={data}",
                f"--username={SYSTEM_USER}",
                "--auth=trust",
                "--encoding=UTF8",
                "--locale=C.UTF-8",
                "--no-sync",
            ],
            "initdb",
        )
        options = LISTEN_OPTIONS if durable else f"{TEST_OPTIONS} {LISTEN_OPTIONS}"
        port = _start(programs, data, root, log, options)
        try:
            yield PostgresServer(f"postgresql://{SYSTEM_USER}@127.0.0.1:{port}/postgres")
        finally:
            _run([str(programs / "pg_ctl"), f"--pgdata={data}", "--mode=fast", "stop"], "pg_ctl")
    finally:
        shutil.rmtree(root, ignore_errors=True)


def _start(programs: Path, data: Path, socket_dir: Path, log: Path, settings: str) -> int:
    """Start the cluster at ``data`` on a free port (tried again if another took it)."""
    failure = PostgresUnavailableError("pg_ctl start was not run")
    for _ in range(START_ATTEMPTS):
        port = free_port()
        options = f"-p {port} -k {socket_dir} {settings}"
        try:
            _run(
                [
                    str(programs / "pg_ctl"),
                    f"--pgdata={data}",
                    f"--log={log}",
                    "--wait",
                    "--timeout=60",
                    f"--options={options}",
                    "start",
                ],
                "pg_ctl start",
                log,
            )
        except PostgresUnavailableError as exc:
            failure = exc
            continue
        return port
    raise failure


@contextmanager
def postgres_server() -> Iterator[PostgresServer]:
    """``DEMOSHAPE_TEST_POSTGRES_URL`` if it answers, else a throwaway cluster."""
    given = os.environ.get(URL_VARIABLE)
    if given:
        if reachable(given):
            server = PostgresServer(given)
            try:
                yield server
            finally:
                server.drop_template()
            return
        warnings.warn(f"{URL_VARIABLE} does not answer: starting a throwaway cluster", stacklevel=2)
    with throwaway_cluster() as server:
        yield server
