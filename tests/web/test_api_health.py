"""/api/health: ok, or 503 naming the failed check (database, migrations, planner files);
/api/health/details says, to an experimenter, what each check found."""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager
from typing import Any

import pytest
from alembic import command
from fastapi.testclient import TestClient
from sqlalchemy.exc import OperationalError
from sqlalchemy.orm import Session

from demoshape.client import ApiClient
from demoshape.services import planners, studies
from demoshape.services.context import ServiceContext
from demoshape.settings import Settings
from demoshape.store.migrate import alembic_config, head_revisions


def test_a_healthy_server_says_ok(client: TestClient, study_id: int, database_backend: str) -> None:
    anyone = ApiClient(client, headers={"Authorization": ""})
    response = anyone.raw.health()
    assert response.status_code == 200
    assert response.json() == {"status": "ok", "failed": []}
    assert anyone.raw.health_details().status_code == 401
    details = ApiClient(client).raw.health_details()
    assert details.status_code == 200
    body = details.json()
    assert body["status"] == "ok"
    assert body["database"] == database_backend
    assert body["failed"] == []
    checkpoints = {"checkpoint"} if database_backend == "sqlite" else set()
    checks = {"database", "migrations", "planners", "disk", "backups", *checkpoints}
    assert set(body["checks"]) == checks
    assert all(check["ok"] for check in body["checks"].values())


def _unhealthy(client: TestClient) -> dict[str, object]:
    """The open answer (names only, 503), then the details an experimenter gets."""
    anyone = ApiClient(client, headers={"Authorization": ""}).raw.health()
    assert anyone.status_code == 503
    assert set(anyone.json()) == {"status", "failed"}
    response = ApiClient(client).raw.health_details()
    assert response.status_code == 503
    body: dict[str, object] = response.json()
    assert {k: body[k] for k in ("status", "failed")} == anyone.json()
    return body


def test_a_missing_planner_file_degrades_the_server_and_is_named(
    client: TestClient, study_id: int
) -> None:
    adaptive = ApiClient(client).raw.create_study("paper-ballthrow-adaptive")
    assert adaptive.status_code == 201
    context: ServiceContext = client.app.state.context  # type: ignore[attr-defined]
    protocol = studies.study(context, study_id).protocol
    path = planners.planner_file(context.data_dir, protocol)
    assert path is not None
    path.unlink()
    body: Any = _unhealthy(client)
    assert body["status"] == "degraded"
    assert body["failed"] == ["planners"]
    assert body["checks"]["planners"]["detail"] == f"study {study_id}: {path} is missing"


def test_a_database_behind_the_newest_migration_is_unavailable(client: TestClient) -> None:
    settings: Settings = client.app.state.settings  # type: ignore[attr-defined]
    command.stamp(alembic_config(settings.database_url), "0001")
    body: Any = _unhealthy(client)
    assert body["status"] == "unavailable"
    assert body["failed"] == ["migrations"]
    newest = ", ".join(sorted(head_revisions()))
    assert newest != "0001"
    assert body["checks"]["migrations"]["detail"] == f"at 0001, the newest is {newest}"
    assert "planners" not in body["checks"]


def test_a_database_that_does_not_answer_is_unavailable(
    client: TestClient, monkeypatch: pytest.MonkeyPatch
) -> None:
    @contextmanager
    def unreachable() -> Iterator[Session]:
        raise OperationalError("SELECT 1", {}, Exception("connection refused"))
        yield  # pragma: no cover

    context: ServiceContext = client.app.state.context  # type: ignore[attr-defined]
    monkeypatch.setattr(context.database, "reading", unreachable)
    body: Any = _unhealthy(client)
    assert body["failed"] == ["database"]
    assert body["checks"]["database"]["detail"] == "Exception: connection refused"
