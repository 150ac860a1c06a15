"""``GET /api/health``: the checks of :mod:`demoshape.services.health`; 503 unless ``ok``."""

from __future__ import annotations

from typing import Annotated, Literal

from fastapi import APIRouter, Depends, Request, Response
from pydantic import BaseModel, ConfigDict

from demoshape.services.health import HealthChecks
from demoshape.web.routing import ApiRoute

router = APIRouter(prefix="/api", tags=["health"], route_class=ApiRoute)


class CheckOut(BaseModel):
    """One check: whether it passed, and what was found."""

    model_config = ConfigDict(from_attributes=True)

    ok: bool
    detail: str


class HealthOut(BaseModel):
    """The server's health; ``failed`` names the checks that did not pass."""

    model_config = ConfigDict(from_attributes=True)

    status: Literal["ok", "degraded", "unavailable"]
    database: str
    checks: dict[str, CheckOut]
    failed: list[str]


async def get_checks(request: Request) -> HealthChecks:
    """The app's health checks."""
    checks: HealthChecks = request.app.state.health
    return checks


@router.get("/health", responses={503: {"model": HealthOut, "description": "Not healthy"}})
def health(checks: Annotated[HealthChecks, Depends(get_checks)], response: Response) -> HealthOut:
    """``ok`` (200), or ``degraded``/``unavailable`` (503) with the failed checks."""
    result = HealthOut.model_validate(checks.run())
    if result.status != "ok":
        response.status_code = 503
    return result
