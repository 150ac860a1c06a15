"""One SQLite file shared by a running server and every process that opens it beside it.

A real ``demoshape serve`` on SQLite takes throws from stations and listings from readers while
the CLI commands that open the database (and the ``sqlite3`` shell) run beside it, again and
again; then the server is killed with SIGKILL. Nothing acknowledged may be missing from the
file, no request may answer 5xx, the server must never hold a deleted database file (SQLite
deletes the ``-wal`` and ``-shm`` of a database it believes nobody else has open), and the file
must pass ``PRAGMA integrity_check``.
"""

from __future__ import annotations

import json
import os
import random
import shutil
import sqlite3
import subprocess
import sys
import threading
from collections.abc import Callable, Iterator
from contextlib import closing
from dataclasses import dataclass, field
from functools import partial
from pathlib import Path

import httpx
import pytest

from demoshape.client import connect
from support.api import TOKEN
from support.server import Server
from support.shared_data import FORWARD, needs_shared
from support.walk import throw_for

pytestmark = pytest.mark.slow

ROUNDS = 3
STATIONS = 3


@dataclass
class Traffic:
    """What the stations and readers saw: acknowledged throws and any server error."""

    stop: threading.Event = field(default_factory=threading.Event)
    killed: threading.Event = field(default_factory=threading.Event)
    lock: threading.Lock = field(default_factory=threading.Lock)
    stored: set[int] = field(default_factory=set)
    studies: set[int] = field(default_factory=set)
    server_errors: list[str] = field(default_factory=list)
    failures: list[BaseException] = field(default_factory=list)

    def error(self, response: httpx.Response) -> None:
        """Note a 5xx answer."""
        with self.lock:
            self.server_errors.append(f"{response.status_code} {response.text[:200]}")


def _station(server: Server, study_id: int, seed: int, traffic: Traffic) -> None:
    """Throw for one participant after another until told to stop."""
    rng = random.Random(seed)
    with connect(server.url, TOKEN, timeout_s=30) as api:
        pid: int | None = None
        throws = 0
        while not traffic.stop.is_set():
            if pid is None:
                pid = int(api.enrol(study_id)["id"])
                api.end_familiarisation(pid)
            session = api.raw.session(pid)
            if session.status_code >= 500:
                traffic.error(session)
                continue
            body = session.json()
            if body["state"] != "block":
                pid = None
                continue
            distance = throw_for(body["next"], rng)
            key = f"station-{seed}-{throws}"
            throws += 1
            answer = api.raw.submit_demonstration(
                pid, {"landing_distance_m": distance}, idempotency_key=key
            )
            if answer.status_code >= 500:
                traffic.error(answer)
            elif answer.status_code == 201:
                with traffic.lock:
                    traffic.stored.add(int(answer.json()["demonstration"]["id"]))


def _reader(server: Server, traffic: Traffic) -> None:
    """List the studies and their participants until told to stop."""
    with connect(server.url, TOKEN, timeout_s=30) as api:
        while not traffic.stop.is_set():
            for response in (api.raw.studies(), api.raw.health_details()):
                if response.status_code >= 500:
                    traffic.error(response)


def _guarded(target: Callable[[], None], traffic: Traffic) -> Callable[[], None]:
    def run() -> None:
        try:
            target()
        except BaseException as exc:  # reported by the test, not lost in a thread
            if isinstance(exc, httpx.TransportError) and traffic.killed.is_set():
                return  # the request the kill cut short was never acknowledged
            with traffic.lock:
                traffic.failures.append(exc)

    return run


@pytest.fixture
def traffic(tmp_path: Path) -> Iterator[tuple[Server, Traffic]]:
    """A server on a SQLite file with stations and readers at work on it."""
    server = Server(tmp_path)
    server.start()
    traffic = Traffic()
    with connect(server.url, TOKEN, timeout_s=30) as api:
        study_id = int(api.create_study("paper-ballthrow")["id"])
        traffic.studies.add(study_id)
    jobs = [partial(_station, server, study_id, seed, traffic) for seed in range(STATIONS)]
    jobs.append(partial(_reader, server, traffic))
    workers = [threading.Thread(target=_guarded(job, traffic)) for job in jobs]
    for worker in workers:
        worker.start()
    try:
        yield server, traffic
    finally:
        traffic.stop.set()
        for worker in workers:
            worker.join(timeout=60)
        server.kill()


def _deleted_database_files(pid: int, database: Path) -> list[str]:
    """The server's open descriptors on a deleted file of the database (``-wal``, ``-shm``)."""
    found = []
    for descriptor in Path(f"/proc/{pid}/fd").iterdir():
        try:
            target = str(descriptor.readlink())
        except FileNotFoundError:  # closed meanwhile
            continue
        if target.startswith(str(database)) and target.endswith("(deleted)"):
            found.append(target)
    return found


def _cli(server: Server, *args: str) -> subprocess.CompletedProcess[str]:
    environment = os.environ | {
        "DATABASE_URL": server.database_url,
        "DEMOSHAPE_DATA_DIR": str(server.root / "data"),
    }
    command = [str(Path(sys.executable).with_name("demoshape")), *args]
    return subprocess.run(command, env=environment, capture_output=True, text=True, timeout=300)


def _commands(server: Server, study_id: int, round_index: int) -> list[list[str]]:
    backups = server.root / "backups-beside"
    backups.mkdir(exist_ok=True)
    return [
        ["token", "create", f"beside-{round_index}"],
        ["token", "list", "--json"],
        ["user", "list", "--json"],
        ["backup", "--to", str(backups / f"round-{round_index}.db")],
        ["analyze", "--study", str(study_id), "--json"],
        ["import-paper-data", str(FORWARD), "--study", f"imported-{round_index}", "--json"],
    ]


def _sqlite_shell(database: Path) -> subprocess.CompletedProcess[str]:
    shell = shutil.which("sqlite3")
    assert shell is not None, "the sqlite3 shell is missing (Debian's package sqlite3)"
    query = "SELECT count(*) FROM demonstrations;"
    return subprocess.run([shell, str(database), query], capture_output=True, text=True)


def _imported_study_id(output: str) -> int:
    return int(json.loads(output)["study_id"])


@needs_shared
def test_nothing_acknowledged_is_lost_with_the_cli_beside_the_server(
    traffic: tuple[Server, Traffic],
) -> None:
    server, seen = traffic
    assert server.process is not None
    pid = server.process.pid
    database = server.root / "demoshape.db"
    study_id = next(iter(seen.studies))
    deleted: list[str] = []
    for round_index in range(ROUNDS):
        for command in _commands(server, study_id, round_index):
            done = _cli(server, *command)
            assert done.returncode == 0, (command, done.stderr)
            if command[0] == "import-paper-data":
                seen.studies.add(_imported_study_id(done.stdout))
            deleted += _deleted_database_files(pid, database)
        shell = _sqlite_shell(database)
        assert shell.returncode == 0, shell.stderr
        deleted += _deleted_database_files(pid, database)
    seen.killed.set()
    server.kill()  # while the stations throw
    seen.stop.set()

    assert not seen.failures, seen.failures
    assert seen.server_errors == []
    assert deleted == []
    assert len(seen.stored) > 50  # the stations were busy all along
    with closing(sqlite3.connect(database)) as connection:
        assert connection.execute("PRAGMA integrity_check").fetchall() == [("ok",)]
        in_file = {row[0] for row in connection.execute("SELECT id FROM demonstrations")}
        studies = {row[0] for row in connection.execute("SELECT id FROM studies")}
    assert seen.stored - in_file == set()
    assert seen.studies - studies == set()
