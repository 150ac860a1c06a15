"""Path parameters for database ids (bounded, so no id can overflow a database integer)."""

from __future__ import annotations

from typing import Annotated

from fastapi import Path

StudyId = Annotated[int, Path(ge=1, le=2**53, description="A study id.")]
ParticipantId = Annotated[int, Path(ge=1, le=2**53, description="A participant id.")]
DemonstrationId = Annotated[int, Path(ge=1, le=2**53, description="A demonstration id.")]
