"""``GET /api/health`` for anyone and ``GET /api/health/details`` for experimenters.

``GET /api/health`` (anyone: the status and the failed checks' names) and
``GET /api/health/details`` (experimenters: what each check found, the server's backups); 200
for ``ok`` and ``warning`` (everything is stored), 503 otherwise.

The open answer names no path, database or driver message: anyone who reaches the port may
poll it (Docker does). The price is a second, authenticated call to see why a check failed.
"""

from __future__ import annotations

from datetime import datetime
from pathlib import PurePath
from typing import Annotated, Literal

from fastapi import APIRouter, Depends, Request, Response
from pydantic import BaseModel, ConfigDict, Field, field_validator

from demoshape.services.health import SERVING, Health, HealthChecks
from demoshape.web.deps import Experimenter
from demoshape.web.routing import ApiRoute

router = APIRouter(prefix="/api", tags=["health"], route_class=ApiRoute)


class CheckOut(BaseModel):
    """One check: whether it passed, and what was found."""

    model_config = ConfigDict(from_attributes=True)

    ok: bool
    detail: str
    severity: Literal["critical", "degraded", "warning"] = Field(
        description="What a failure means: critical (503 unavailable), degraded (503) or "
        "warning (200: everything is still stored)"
    )


class BackupOut(BaseModel):
    """One of the server's own backups (``DATA_DIR/backups``)."""

    model_config = ConfigDict(from_attributes=True)

    path: str
    taken_at: datetime
    kind: Literal["scheduled", "before-migration"]
    size_bytes: int
    before_revision: str | None

    @field_validator("path", mode="before")
    @classmethod
    def _as_text(cls, value: object) -> object:
        return str(value) if isinstance(value, PurePath) else value


class HealthOut(BaseModel):
    """The server's health; ``failed`` names the checks that did not pass."""

    model_config = ConfigDict(from_attributes=True)

    status: Literal["ok", "warning", "degraded", "unavailable"]
    failed: list[str]


class HealthDetailsOut(HealthOut):
    """The server's health with what each check found and the server's backups."""

    database: str
    checks: dict[str, CheckOut]
    backups: list[BackupOut]


async def get_checks(request: Request) -> HealthChecks:
    """The app's health checks."""
    checks: HealthChecks = request.app.state.health
    return checks


def _run(checks: HealthChecks, response: Response) -> Health:
    result = checks.run()
    if result.status not in SERVING:
        response.status_code = 503
    return result


@router.get("/health", responses={503: {"model": HealthOut, "description": "Not healthy"}})
def health(checks: Annotated[HealthChecks, Depends(get_checks)], response: Response) -> HealthOut:
    """``ok`` or ``warning`` (200), or ``degraded``/``unavailable`` (503), naming the failed
    checks."""
    return HealthOut.model_validate(_run(checks, response))


@router.get(
    "/health/details",
    dependencies=[Experimenter],
    responses={503: {"model": HealthDetailsOut, "description": "Not healthy"}},
)
def health_details(
    checks: Annotated[HealthChecks, Depends(get_checks)], response: Response
) -> HealthDetailsOut:
    """As ``/api/health``, with the database's dialect and what each check found."""
    return HealthDetailsOut.model_validate(_run(checks, response))
