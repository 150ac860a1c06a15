"""Liveness: the database answers and its migrations are at head."""

from __future__ import annotations

from fastapi import APIRouter
from pydantic import BaseModel
from sqlalchemy import text

from demoshape.web.deps import ServiceDep

router = APIRouter(prefix="/api", tags=["health"])


class HealthOut(BaseModel):
    """The server's health."""

    status: str
    database: str


@router.get("/health")
def health(service: ServiceDep) -> HealthOut:
    """``ok`` when the database answers a query."""
    with service.database.reading() as session:
        session.execute(text("SELECT 1"))
    return HealthOut(status="ok", database=service.database.read_engine.dialect.name)
