"""``demoshape backup`` and ``restore``: a round trip keeps every export equal; bad input exits 2.

The backend is a fixture parameter, so every test runs on each database the tests can reach.
"""

from __future__ import annotations

import itertools
import json
import sqlite3
from collections.abc import Callable, Iterator
from contextlib import ExitStack, closing
from pathlib import Path
from typing import Any

import pytest
from alembic import command
from fastapi.testclient import TestClient
from typer.testing import CliRunner

from demoshape.cli import app
from demoshape.client import ApiClient
from demoshape.services import exports as export
from demoshape.services import studies
from demoshape.services.context import ServiceContext
from demoshape.store.database import Database
from demoshape.store.migrate import alembic_config, is_at_head
from demoshape.web.app import create_app
from support.api import AUTH, settings_for
from support.databases import fresh_database
from support.walk import walk

runner = CliRunner()
NewDatabase = Callable[[], str]


@pytest.fixture
def new_database(
    database_backend: str, tmp_path: Path, request: pytest.FixtureRequest
) -> Iterator[NewDatabase]:
    """Makes empty databases on the backend under test and returns their URLs."""
    numbers = itertools.count()
    with ExitStack() as stack:

        def make() -> str:
            root = tmp_path / f"database-{next(numbers)}"
            root.mkdir()
            return stack.enter_context(fresh_database(database_backend, root, request))

        yield make


def cli(url: str, *args: str) -> tuple[int, str, str]:
    """Run the command line on ``DATABASE_URL=url``: exit code, stdout, stderr."""
    result = runner.invoke(app, list(args), env={"DATABASE_URL": url})
    return result.exit_code, result.stdout, result.stderr


def populate(api: ApiClient) -> int:
    """A study with a finished participant, one mid-session and a withdrawn one."""
    study = api.create_study("paper-ballthrow")["id"]
    finished, partial, withdrawn = (api.enrol(study)["id"] for _ in range(3))
    walk(api, finished, seed=1)
    walk(api, partial, seed=2, stop_after=9)
    walk(api, withdrawn, seed=3, stop_after=2)
    response = api.raw.withdraw(withdrawn, "left")
    assert response.status_code == 200, response.text
    return int(study)


def api_exports(api: ApiClient, study: int) -> tuple[Any, str]:
    """The study's JSON and CSV exports over the API."""
    return api.export(study, "json"), api.export(study, "csv")


def stored(url: str, root: Path) -> list[dict[str, Any]]:
    """The JSON export of every study in the database at ``url`` (read only)."""
    database = Database(url)
    try:
        context = ServiceContext(database, root / "data")
        return [export.to_json(export.read_study(context, i.id)) for i in studies.studies(context)]
    finally:
        database.dispose()


def test_a_restored_backup_exports_exactly_what_was_backed_up(
    new_database: NewDatabase, tmp_path: Path
) -> None:
    source, target = new_database(), new_database()
    backup_file = tmp_path / "study.backup"
    with TestClient(create_app(settings_for(tmp_path, source)), headers=AUTH) as client:
        study = populate(ApiClient(client))
        before = api_exports(ApiClient(client), study)
        assert len(before[0]["participants"]) == 3
        # Taken while the server runs (on SQLite the newest rows are still in the WAL).
        code, out, err = cli(source, "backup", "--to", str(backup_file), "--json")
        assert code == 0, err
        result = json.loads(out)
        assert result["file"] == str(backup_file)
        assert result["studies"] == 1
        ApiClient(client).enrol(study)  # after: not in the backup
    assert [p.name for p in tmp_path.iterdir() if p.name.endswith(".tmp")] == []

    code, out, err = cli(target, "restore", str(backup_file), "--json")
    assert code == 0, err
    assert json.loads(out)["studies"] == 1
    assert json.loads(out)["replaced_studies"] == 0
    assert is_at_head(target)
    with TestClient(create_app(settings_for(tmp_path, target)), headers=AUTH) as client:
        assert api_exports(ApiClient(client), study) == before


def test_a_backup_of_an_older_schema_is_migrated_to_head(
    new_database: NewDatabase, tmp_path: Path
) -> None:
    source, target = new_database(), new_database()
    command.upgrade(alembic_config(source), "0001")
    assert cli(source, "backup", "--to", str(tmp_path / "old.backup"))[0] == 0
    code, out, err = cli(target, "restore", str(tmp_path / "old.backup"))
    assert code == 0, err
    assert out.startswith("restored 0 studies")
    assert is_at_head(target)


@pytest.fixture
def occupied(new_database: NewDatabase, tmp_path: Path) -> tuple[str, Path]:
    """A database holding one study, and a backup of another database with one study."""
    other, url = new_database(), new_database()
    with TestClient(create_app(settings_for(tmp_path, other)), headers=AUTH) as client:
        ApiClient(client).create_study("paper-ballthrow", name="backed up")
    assert cli(other, "backup", "--to", str(tmp_path / "other.backup"))[0] == 0
    with TestClient(create_app(settings_for(tmp_path, url)), headers=AUTH) as client:
        study = ApiClient(client).create_study("paper-ballthrow", name="kept")
        ApiClient(client).enrol(study["id"])
    return url, tmp_path / "other.backup"


def _sqlite_without_migrations(path: Path) -> Path:
    with closing(sqlite3.connect(path)) as connection:
        connection.execute("CREATE TABLE notes (text TEXT)")
    return path


NOT_A_BACKUP = {
    "missing": ("there is no backup file at",) * 2,
    "folder": ("there is no backup file at",) * 2,
    "text": ("is not a SQLite backup", "is not a pg_dump archive"),
    "unmigrated": ("no alembic_version", "is not a pg_dump archive (it is a SQLite file"),
}


@pytest.mark.parametrize("case", NOT_A_BACKUP)
def test_restore_refuses_what_is_not_a_backup(
    occupied: tuple[str, Path], tmp_path: Path, database_backend: str, case: str
) -> None:
    url, _ = occupied
    path = {
        "missing": tmp_path / "missing.backup",
        "folder": tmp_path,
        "text": tmp_path / "notes.txt",
        "unmigrated": tmp_path / "plain.sqlite",
    }[case]
    if case == "text":
        path.write_text("hello")
    if case == "unmigrated":
        _sqlite_without_migrations(path)
    before = stored(url, tmp_path)
    code, out, err = cli(url, "restore", str(path), "--force")
    assert code == 2
    assert out == ""
    assert err.startswith("error: ")
    assert NOT_A_BACKUP[case][database_backend == "postgresql"] in err
    assert "Traceback" not in err
    assert stored(url, tmp_path) == before


def test_restore_replaces_a_database_with_studies_only_with_force(
    occupied: tuple[str, Path], tmp_path: Path, database_backend: str
) -> None:
    url, backup_file = occupied
    before = stored(url, tmp_path)
    code, _, err = cli(url, "restore", str(backup_file))
    assert code == 2
    assert err == "error: the database already holds 1 study; pass --force to replace it\n"
    assert stored(url, tmp_path) == before

    code, out, err = cli(url, "restore", str(backup_file), "--force")
    assert code == 0, err
    assert out == f"restored 1 study ({database_backend}) from {backup_file}, replacing 1\n"
    assert [s["study"]["name"] for s in stored(url, tmp_path)] == ["backed up"]


def test_a_failed_backup_leaves_the_target_file_as_it_was(
    new_database: NewDatabase, tmp_path: Path, database_backend: str
) -> None:
    folder = tmp_path / "backups"
    folder.mkdir()
    target = folder / "nightly.backup"
    target.write_bytes(b"yesterday's backup")
    never_migrated = new_database()
    if database_backend == "sqlite":
        _sqlite_without_migrations(tmp_path / "database-0" / "demoshape.db")
    code, _, err = cli(never_migrated, "backup", "--to", str(target))
    assert code == 2
    assert "error: the database has no alembic_version table" in err
    assert [p.name for p in folder.iterdir()] == ["nightly.backup"]
    assert target.read_bytes() == b"yesterday's backup"


@pytest.mark.parametrize(
    ("url", "message"),
    [
        ("sqlite:///{root}/absent.db", "there is no SQLite database at"),
        ("sqlite://", "in-memory"),
        ("mysql://u@localhost/db", "SQLite and PostgreSQL"),
        ("postgresql+psycopg://u@127.0.0.1:1/db", "cannot read the database"),
    ],
)
def test_backup_refuses_a_database_it_cannot_copy(tmp_path: Path, url: str, message: str) -> None:
    code, out, err = cli(url.format(root=tmp_path), "backup", "--to", str(tmp_path / "x.backup"))
    assert (code, out) == (2, "")
    assert err.startswith("error: ") and message in err
    assert list(tmp_path.iterdir()) == []


def test_backup_needs_a_file_in_an_existing_folder(database_url: str, tmp_path: Path) -> None:
    code, _, err = cli(database_url, "backup", "--to", str(tmp_path / "absent" / "x.backup"))
    assert code == 2
    assert err == f"error: the folder {tmp_path / 'absent'} does not exist\n"
    code, _, err = cli(database_url, "backup", "--to", str(tmp_path))
    assert code == 2
    assert err == f"error: {tmp_path} is a folder: name the backup file\n"
