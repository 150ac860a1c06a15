"""The bodies of a study's name, archive and participant counts (``PATCH /api/studies/{id}``,
``StudyOut.participants``)."""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import AfterValidator, BaseModel, ConfigDict, Field, model_validator

from demoshape.study.names import MAX_LENGTH, is_id
from demoshape.study.text import NoNul


def _not_digits(value: str) -> str:
    if is_id(value.strip()):
        raise ValueError("a study's name may not be all digits (it would read as an id)")
    if not value.strip():
        raise ValueError("a study's name may not be blank")
    return value


StudyName = Annotated[
    str,
    Field(strict=True, min_length=1, max_length=MAX_LENGTH),
    NoNul,
    AfterValidator(_not_digits),
]


class StudyPatchIn(BaseModel):
    """A new name and/or the archive flag; what is left out stays as it is."""

    model_config = ConfigDict(extra="forbid")

    name: StudyName | None = None
    archived: bool | None = Field(
        default=None,
        strict=True,
        description="true: archive (kept whole, hidden from the list, enrolment refused); "
        "false: unarchive.",
    )

    @model_validator(mode="after")
    def _something(self) -> StudyPatchIn:
        if self.name is None and self.archived is None:
            raise ValueError("give 'name', 'archived' or both")
        return self


class ParticipantCountsOut(BaseModel):
    """A study's participants: every one enrolled (done and withdrawn included), those whose
    session is done, those who withdrew."""

    enrolled: int
    done: int
    withdrawn: int


class PlannerStatusOut(BaseModel):
    """The state of a study's planner: ``ready``, ``solving`` (its exact policy is solved off
    the request path; the study's active blocks wait for it, its familiarisation and natural
    blocks do not) or ``failed`` (``detail`` says why; a restart of the server tries again)."""

    state: Literal["solving", "ready", "failed"]
    detail: str | None = Field(description="Why the solve failed, or what is being solved.")
    retry_after_s: int | None = Field(
        description="While solving: seconds to wait before asking again (else null)."
    )
