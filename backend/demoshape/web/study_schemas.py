"""The bodies of a study: creation, protocol replacement, name and archive, answers.

The bodies of a study: its creation (a preset or a protocol), its protocol's replacement, its
name and archive (``PATCH /api/studies/{id}``), and the study as answered, with its
participants' counts and its planner's state.
"""

from __future__ import annotations

from datetime import datetime
from typing import Annotated, Any, Literal

from pydantic import AfterValidator, BaseModel, ConfigDict, Field, model_validator

from demoshape.study.names import MAX_LENGTH, is_id
from demoshape.study.protocol import PRESETS, Protocol, paper_ballthrow
from demoshape.study.schema_rules import at_least_one, exactly_one
from demoshape.study.text import REFUSED, PlainText
from demoshape.web.request_body import RequestBody


def _not_digits(value: str) -> str:
    if is_id(value.strip()):
        raise ValueError("a study's name may not be all digits (it would read as an id)")
    if not value.strip():
        raise ValueError("a study's name may not be blank")
    return value


# What _not_digits and PlainText let through, as one pattern: none of the characters PlainText
# refuses, and once stripped of spaces not empty and not all ASCII digits (a character that is
# neither, or a space between two).
_OK = f"[^{REFUSED}]*"
NAME_PATTERN = (
    rf"^(?:{_OK}[^\s0-9{REFUSED}]{_OK}"
    rf"|{_OK}[^\s{REFUSED}]{_OK}\s{_OK}[^\s{REFUSED}]{_OK})$"
)

StudyName = Annotated[
    str,
    Field(
        strict=True,
        min_length=1,
        max_length=MAX_LENGTH,
        json_schema_extra={"pattern": NAME_PATTERN},
    ),
    PlainText,
    AfterValidator(_not_digits),
]


class StudyPatchIn(RequestBody):
    """A new name and/or the archive flag; what is left out stays as it is."""

    model_config = ConfigDict(json_schema_extra=at_least_one("name", "archived"))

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


PresetName = Literal["paper-ballthrow", "paper-ballthrow-adaptive", "paper-ballthrow-2d"]
PAPER_PROTOCOL = paper_ballthrow().model_dump(mode="json")
"""The paper's protocol as a request gives it: the documented example of a protocol."""


class StudyIn(RequestBody):
    """A study from a preset or from a full protocol."""

    model_config = ConfigDict(
        json_schema_extra=exactly_one("preset", "protocol")
        | {"examples": [{"preset": "paper-ballthrow"}, {"protocol": PAPER_PROTOCOL}]},
    )

    preset: PresetName | None = None
    protocol: Protocol | None = None
    name: StudyName | None = Field(
        default=None, description="Unique, not all digits; default: the protocol's, numbered."
    )

    @model_validator(mode="after")
    def _one_source(self) -> StudyIn:
        _check_one_source(self.preset, self.protocol)
        return self

    def resolved_protocol(self) -> Protocol:
        """The protocol given, or the preset's."""
        return _resolved(self.preset, self.protocol)


def _check_one_source(preset: str | None, protocol: Protocol | None) -> None:
    if (preset is None) == (protocol is None):
        raise ValueError("give exactly one of 'preset' and 'protocol'")


def _resolved(preset: str | None, protocol: Protocol | None) -> Protocol:
    return protocol if protocol is not None else PRESETS[str(preset)]()


class ProtocolIn(RequestBody):
    """A replacement protocol, from a preset or given whole (allowed until the first
    participant is enrolled)."""

    model_config = ConfigDict(
        json_schema_extra=exactly_one("preset", "protocol")
        | {"examples": [{"preset": "paper-ballthrow-adaptive"}, {"protocol": PAPER_PROTOCOL}]},
    )

    preset: PresetName | None = None
    protocol: Protocol | None = None

    @model_validator(mode="after")
    def _one_source(self) -> ProtocolIn:
        _check_one_source(self.preset, self.protocol)
        return self

    def resolved_protocol(self) -> Protocol:
        """The protocol given, or the preset's."""
        return _resolved(self.preset, self.protocol)


class StudyOut(BaseModel):
    """A study and its current protocol."""

    id: int
    name: str
    created_at: datetime
    protocol_version: int
    protocol_checksum: str
    protocol: dict[str, Any]
    frozen: bool
    archived: bool
    archived_at: datetime | None = Field(description="When it was archived; null: it is not.")
    participants: ParticipantCountsOut
    planner: PlannerStatusOut
