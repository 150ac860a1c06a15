"""/api/health over what keeps the data: the disk, the WAL checkpoints, a malformed file, the
server's own backups. A warning answers 200 (everything is still stored); a database that
cannot be written or that SQLite reports malformed answers 503."""

from __future__ import annotations

import logging
import sqlite3
import stat
import subprocess
import sys
import time
from collections.abc import Callable, Iterator
from contextlib import closing
from dataclasses import dataclass, replace
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

import pytest
from fastapi.testclient import TestClient

from demoshape.client import ApiClient
from demoshape.services.context import ServiceContext
from demoshape.services.health import HealthChecks
from demoshape.store.checkpoint import CheckpointState
from demoshape.web.app import create_app
from support.api import AUTH, settings_for
from support.walk import submit


@dataclass(frozen=True)
class Usage:
    """A disk that has ``free`` bytes left."""

    free: int


@pytest.fixture
def sqlite_client(tmp_path: Path) -> Iterator[TestClient]:
    """A client of a fresh app on a SQLite file (the checkpointer and the backups are its)."""
    with TestClient(create_app(settings_for(tmp_path)), headers=AUTH) as client:
        yield client


def _health(client: TestClient) -> HealthChecks:
    checks: HealthChecks = client.app.state.health  # type: ignore[attr-defined]
    return checks


def _answers(client: TestClient) -> tuple[int, dict[str, Any], dict[str, Any]]:
    """The open answer's status and body, then the details."""
    open_answer = ApiClient(client, headers={"Authorization": ""}).raw.health()
    details = ApiClient(client).raw.health_details()
    assert details.status_code == open_answer.status_code
    return open_answer.status_code, open_answer.json(), details.json()


def _until(condition: Callable[[], bool], timeout_s: float = 60.0) -> None:
    deadline = time.monotonic() + timeout_s
    while not condition():
        assert time.monotonic() < deadline, "the condition never held"
        time.sleep(0.02)


def test_low_disk_warns_with_200_and_a_full_disk_is_503(client: TestClient) -> None:
    checks = _health(client)
    watch = checks.storage
    checks.storage = replace(watch, disk_usage=lambda _path: Usage(100 * 2**20))
    code, anyone, details = _answers(client)
    assert (code, anyone) == (200, {"status": "warning", "failed": ["disk"]})
    assert details["checks"]["disk"]["severity"] == "warning"
    assert "100 MiB free" in details["checks"]["disk"]["detail"]

    checks.storage = replace(watch, disk_usage=lambda _path: Usage(4096))
    code, anyone, details = _answers(client)
    assert (code, anyone) == (503, {"status": "unavailable", "failed": ["disk"]})
    assert "the disk is full" in details["checks"]["disk"]["detail"]


def test_failing_checkpoints_warn_with_200_and_say_why(sqlite_client: TestClient) -> None:
    client = sqlite_client
    checks = _health(client)
    failing = CheckpointState(
        attempts=9,
        failures=3,
        failing_since=datetime(2026, 5, 4, 9, 0, tzinfo=UTC),
        error="SQLITE_FULL: database or disk is full",
        error_kind="disk",
    )
    checks.storage = replace(checks.storage, checkpoint=lambda: failing)
    code, anyone, details = _answers(client)
    assert (code, anyone) == (200, {"status": "warning", "failed": ["checkpoint"]})
    detail = details["checks"]["checkpoint"]["detail"]
    assert "3 failed in a row since 09:00:00Z" in detail and "SQLITE_FULL" in detail


def _corrupt_table(database: Path, table: str) -> None:
    """Overwrite ``table``'s root page with garbage, from another process (this one has the
    file open through SQLite: it must not open and close a descriptor of it)."""
    with closing(sqlite3.connect(f"{database.as_uri()}?mode=ro", uri=True)) as reader:
        page_size = reader.execute("PRAGMA page_size").fetchone()[0]
        root = reader.execute(
            "SELECT rootpage FROM sqlite_master WHERE name = ?", (table,)
        ).fetchone()[0]
    script = (
        "import sys; f = open(sys.argv[1], 'r+b'); f.seek(int(sys.argv[2]));"
        "f.write(b'\\xa5' * int(sys.argv[3])); f.close()"
    )
    offset, size = (root - 1) * page_size, page_size
    subprocess.run(
        [sys.executable, "-c", script, str(database), str(offset), str(size)], check=True
    )


def test_a_malformed_database_is_503_and_the_log_says_to_restore(
    sqlite_client: TestClient, caplog: pytest.LogCaptureFixture
) -> None:
    client = sqlite_client
    api = ApiClient(client)
    study = api.create_study("paper-ballthrow")
    pid = api.enrol(study["id"])["id"]
    api.end_familiarisation(pid)
    submit(api, pid, 1.0, "before-the-damage")
    context: ServiceContext = client.app.state.context  # type: ignore[attr-defined]
    database = Path(context.database.url.removeprefix("sqlite:///"))
    with closing(sqlite3.connect(database)) as connection:
        connection.execute("PRAGMA wal_checkpoint(TRUNCATE)")  # every page in the file itself
    _corrupt_table(database, "protocol_versions")
    context.dispose()  # new connections read the damaged pages from the file
    with caplog.at_level(logging.ERROR, logger="demoshape.health"):
        code, anyone, details = _answers(client)
    assert code == 503
    assert anyone["status"] == "unavailable" and "database" in anyone["failed"]
    assert "malformed" in details["checks"]["database"]["detail"]
    lines = [r.getMessage() for r in caplog.records if r.name == "demoshape.health"]
    assert len(lines) == 1 and "demoshape restore --force" in lines[0]


def test_the_server_backs_up_on_schedule_into_its_folder(sqlite_client: TestClient) -> None:
    client = sqlite_client

    def listed() -> list[dict[str, Any]]:
        backups: list[dict[str, Any]] = ApiClient(client).health_details()["backups"]
        return backups

    _until(lambda: len(listed()) == 1)
    backup = listed()[0]
    assert backup["kind"] == "scheduled" and backup["before_revision"] is None
    path = Path(backup["path"])
    assert path.parent.name == "backups"
    assert stat.S_IMODE(path.stat().st_mode) == 0o600
    assert stat.S_IMODE(path.parent.stat().st_mode) == 0o700
    with closing(sqlite3.connect(f"{path.as_uri()}?mode=ro", uri=True)) as copy:
        assert copy.execute("PRAGMA integrity_check").fetchall() == [("ok",)]
    _, _, details = _answers(client)
    assert details["checks"]["backups"]["ok"], details["checks"]["backups"]
