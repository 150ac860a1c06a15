"""Path parameters for database ids (bounded, so no id can overflow a database integer)."""

from __future__ import annotations

from typing import Annotated

from fastapi import Path

# The largest value of an INTEGER column on PostgreSQL (32 bits; SQLite's are 64).
MAX_ID = 2**31 - 1

StudyId = Annotated[int, Path(ge=1, le=MAX_ID, description="A study id.")]
ParticipantId = Annotated[int, Path(ge=1, le=MAX_ID, description="A participant id.")]
DemonstrationId = Annotated[int, Path(ge=1, le=MAX_ID, description="A demonstration id.")]
TokenId = Annotated[int, Path(ge=1, le=MAX_ID, description="An API token id.")]
