"""Bodies of the erasure routes: why a participant is erased, and what the files still hold."""

from __future__ import annotations

from datetime import datetime

from pydantic import BaseModel, ConfigDict, Field

from demoshape.web.schemas import Reason


class ErasureIn(BaseModel):
    """Why a participant's data are erased (kept in the erasure's audit: nothing personal)."""

    model_config = ConfigDict(extra="forbid")

    reason: Reason
    vacuum: bool = Field(
        default=False,
        description="On PostgreSQL, rewrite the erased tables (VACUUM (FULL), then CHECKPOINT) "
        "so their files no longer hold the deleted rows; each table is locked while it is "
        "rewritten. Nothing to do on SQLite, which scrubs every time.",
    )


class ScrubOut(BaseModel):
    """What an erasure's traces left in the database's files."""

    scrubbed: bool = Field(
        description="True when no file of the database holds the erased data any more (never "
        "on PostgreSQL, whose pg_wal the app cannot scrub). False: see remains, and scrub "
        "again (POST /api/erasures/scrub) once the cause is gone."
    )
    remains: list[str] = Field(description="Where the erased data may still be, in words.")


class ErasureOut(ScrubOut):
    """The erasure's audit (nothing personal) and what the scrub after it left."""

    erasure_id: int = Field(description="The audit row's id.")
    study_id: int
    erased_at: datetime
    erased_by: str = Field(description="Who erased: the token or system user.")
