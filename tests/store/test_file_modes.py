"""The database file, its -wal and -shm, the data folder, backups, the policy cache and the BC
models folder are the owner's only (0600 files, 0700 folders), even under umask 000."""

from __future__ import annotations

import os
import stat
from collections.abc import Iterator
from pathlib import Path

import pytest
from fastapi.testclient import TestClient

from demoshape.client import ApiClient
from demoshape.experiments import bc_training
from demoshape.services import bc_files, exports, planners, studies
from demoshape.services.context import ServiceContext
from demoshape.store.backup import backup, restore
from demoshape.web.app import create_app
from support.api import AUTH, settings_for


@pytest.fixture
def open_umask() -> Iterator[None]:
    """umask 000 for the test: every file would be world-readable unless made otherwise."""
    previous = os.umask(0)
    try:
        yield
    finally:
        os.umask(previous)


def _mode(path: Path) -> int:
    return stat.S_IMODE(path.stat().st_mode)


def test_the_database_the_data_folder_and_backups_are_the_owners_only(
    tmp_path: Path, open_umask: None
) -> None:
    settings = settings_for(tmp_path / "fresh")
    with TestClient(create_app(settings), headers=AUTH) as client:
        study_id = int(ApiClient(client).create_study("paper-ballthrow")["id"])
        context: ServiceContext = client.app.state.context  # type: ignore[attr-defined]
        database = tmp_path / "fresh" / "demoshape.db"
        beside = [database.with_name(database.name + s) for s in ("-wal", "-shm")]
        assert all(path.exists() for path in beside)
        assert {p.name: _mode(p) for p in [database, *beside]} == {
            p.name: 0o600 for p in [database, *beside]
        }
        assert _mode(settings.data_dir) == 0o700
        cache = planners.policy_path(context.data_dir, studies.study(context, study_id).protocol)
        assert cache.is_file() and _mode(cache.parent) == 0o700
        models = bc_files.default_models_dir(context.data_dir, study_id)
        bc_training.save_models(models, exports.read_study(context, study_id), {})
        assert _mode(models) == 0o700
    target = tmp_path / "backup.db"
    backup(settings.database_url, target)
    assert _mode(target) == 0o600
    restored = tmp_path / "restored" / "demoshape.db"
    restore(f"sqlite:///{restored}", target, force=False)
    assert _mode(restored) == 0o600 and _mode(restored.parent) == 0o700


def test_an_existing_database_and_data_folder_are_tightened(
    tmp_path: Path, open_umask: None
) -> None:
    settings = settings_for(tmp_path)
    database = tmp_path / "demoshape.db"
    database.touch(0o666)
    settings.data_dir.mkdir(0o777)
    with TestClient(create_app(settings), headers=AUTH):
        assert _mode(database) == 0o600
        assert _mode(settings.data_dir) == 0o700
