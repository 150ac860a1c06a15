"""What an erasure leaves in the database's files, said in its answer, and the scrub after it.

SQLite: another process holding a read transaction on the real file keeps the erased bytes in
the log; the erasure neither waits for it on the event loop nor holds up a station, answers
that the file is not scrubbed, and a scrub once the reader has ended clears the file.
PostgreSQL: a plain erasure leaves the rows' bytes in the table files; the scrub's
``VACUUM (FULL)`` and ``CHECKPOINT`` remove them there, and ``pg_wal`` still holds them, as
the answer says.
"""

from __future__ import annotations

import subprocess
import sys
import threading
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import httpx
import pytest
from fastapi.testclient import TestClient
from sqlalchemy import text

from demoshape.client import ApiClient
from demoshape.services.context import ServiceContext
from demoshape.services.erasure import POSTGRES_TABLES, POSTGRES_WAL, SQLITE_READER
from demoshape.store.database import sqlite_file
from demoshape.web.app import create_app
from support.api import AUTH, settings_for
from support.erased import DEMOGRAPHICS, EXCLUSION_REASON, PAUSE_REASON, full_participant, holds
from support.postgres import PostgresServer

NEEDLES = [PAUSE_REASON.encode(), EXCLUSION_REASON.encode(), DEMOGRAPHICS["gender"].encode()]
# A second process: a read transaction on the file until a line arrives on its stdin.
READER = """
import sqlite3, sys
connection = sqlite3.connect(sys.argv[1], isolation_level=None)
connection.execute("BEGIN")
connection.execute("SELECT count(*) FROM session_events").fetchone()
print("reading", flush=True)
sys.stdin.readline()
connection.execute("COMMIT")
connection.close()
"""


def _context(client: TestClient) -> ServiceContext:
    context: ServiceContext = client.app.state.context  # type: ignore[attr-defined]
    return context


def _erase_in_the_background(api: ApiClient, pid: int) -> tuple[threading.Thread, dict[str, Any]]:
    answers: dict[str, Any] = {}

    def erase() -> None:
        answers["erasure"] = api.raw.erase(pid, "the participant asked")
        answers["done"] = True

    thread = threading.Thread(target=erase)
    thread.start()
    return thread, answers


def test_a_reader_in_another_process_delays_no_station_and_the_answer_says_so(
    tmp_path: Path,
) -> None:
    with TestClient(create_app(settings_for(tmp_path)), headers=AUTH) as client:
        api = ApiClient(client)
        study_id = int(api.create_study("paper-ballthrow")["id"])
        database = sqlite_file(_context(client).database.url)
        assert database is not None
        wal = database.with_name(database.name + "-wal")
        erased = full_participant(api, study_id, 4)
        station = full_participant(api, study_id, 5, distinctive=False)
        reader = subprocess.Popen(
            [sys.executable, "-c", READER, str(database)],
            stdin=subprocess.PIPE,
            stdout=subprocess.PIPE,
            text=True,
        )
        assert reader.stdout is not None and reader.stdin is not None
        try:
            assert reader.stdout.readline() == "reading\n"
            thread, answers = _erase_in_the_background(api, erased["id"])
            # Once the rows are gone the erasure's scrub waits for the reader.
            while api.raw.participant(erased["id"]).status_code == 200:
                pass
            read = api.raw.session(station["id"])
            assert read.status_code == 200, read.text
            assert "done" not in answers, "the station's read waited for the erasure"
            thread.join()
            erasure: httpx.Response = answers["erasure"]
            assert erasure.status_code == 200, erasure.text
            assert (erasure.json()["scrubbed"], erasure.json()["remains"]) == (
                False,
                [SQLITE_READER],
            )
            assert holds(database, NEEDLES) + holds(wal, NEEDLES) != []
        finally:
            reader.stdin.write("\n")
            reader.stdin.close()
            reader.wait()
        assert api.scrub_erasures() == {"scrubbed": True, "remains": []}
        assert holds(database, NEEDLES) == []
        assert holds(wal, NEEDLES) == []


def _strings(folder: Path, needles: list[bytes]) -> list[bytes]:
    """The ``needles`` that ``strings`` finds in the files under ``folder`` (read as root, or
    as the server's user: the cluster's files are its own)."""
    files = sorted(str(path) for path in folder.rglob("*") if path.is_file())
    run = subprocess.run(["strings", "-a", *files], capture_output=True, check=False)
    # A file the server unlinked after the listing (an old relation file) holds nothing now.
    errors = [line for line in run.stderr.decode().splitlines() if "No such file" not in line]
    assert run.returncode == 0 or not errors, run.stderr.decode()
    return [needle for needle in needles if needle in run.stdout]


def _cluster_folders(client: TestClient) -> tuple[Path, Path]:
    """The test database's folder of table files, and the cluster's ``pg_wal``."""
    with _context(client).database.write_engine.connect() as connection:
        data = Path(str(connection.execute(text("SHOW data_directory")).scalar()))
        oid = connection.execute(
            text("SELECT oid FROM pg_database WHERE datname = current_database()")
        ).scalar()
    return data / "base" / str(oid), data / "pg_wal"


def _checkpoint(client: TestClient) -> None:
    with _context(client).database.write_engine.connect() as connection:
        connection.execution_options(isolation_level="AUTOCOMMIT").execute(text("CHECKPOINT"))


@dataclass(frozen=True)
class OnPostgres:
    """An app on a new PostgreSQL database: its test client, its API's client and a paper
    study's id."""

    client: TestClient
    api: ApiClient
    study_id: int


@pytest.fixture
def on_postgres(tmp_path: Path, postgres_server: PostgresServer) -> Iterator[OnPostgres]:
    """A paper study of an app on a new PostgreSQL database."""
    with (
        postgres_server.database() as url,
        TestClient(create_app(settings_for(tmp_path, url)), headers=AUTH) as client,
    ):
        api = ApiClient(client)
        yield OnPostgres(client, api, int(api.create_study("paper-ballthrow")["id"]))


def test_a_vacuum_scrubs_the_postgres_tables_but_pg_wal_keeps_the_data(
    on_postgres: OnPostgres,
) -> None:
    client, api, study_id = on_postgres.client, on_postgres.api, on_postgres.study_id
    erased = full_participant(api, study_id, 4)
    full_participant(api, study_id, 5, distinctive=False)
    tables, wal = _cluster_folders(client)
    _checkpoint(client)
    assert _strings(tables, NEEDLES) == NEEDLES

    answer = api.erase(erased["id"], "the participant asked")
    assert (answer["scrubbed"], answer["remains"]) == (False, [POSTGRES_TABLES, POSTGRES_WAL])
    _checkpoint(client)
    assert _strings(tables, NEEDLES) == NEEDLES

    assert api.scrub_erasures() == {"scrubbed": False, "remains": [POSTGRES_WAL]}
    assert _strings(tables, NEEDLES) == []
    assert _strings(wal, NEEDLES) == NEEDLES


def test_an_erasure_with_vacuum_scrubs_the_postgres_tables_at_once(
    on_postgres: OnPostgres,
) -> None:
    client, api = on_postgres.client, on_postgres.api
    erased = full_participant(api, on_postgres.study_id, 6)
    tables, _wal = _cluster_folders(client)
    _checkpoint(client)
    assert _strings(tables, NEEDLES) == NEEDLES
    answer = api.erase(erased["id"], "the participant asked", vacuum=True)
    assert (answer["scrubbed"], answer["remains"]) == (False, [POSTGRES_WAL])
    assert _strings(tables, NEEDLES) == []
