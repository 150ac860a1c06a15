"""The answer for one participant, with the demographics typed at enrolment.

The answer for one participant: :class:`ParticipantOut` with the demographics typed at
enrolment, which the participant list leaves out (kept apart from the session data, they are
read only when an experimenter asks for that participant).
"""

from __future__ import annotations

from pydantic import BaseModel, Field

from demoshape.web.schemas import ParticipantOut


class DemographicsOut(BaseModel):
    """The demographics typed at enrolment, as stored (null: not given)."""

    age_bracket: str | None
    gender: str | None
    coding_experience: str | None
    ball_throwing_experience: str | None


class ParticipantDetailOut(ParticipantOut):
    """A participant as :class:`ParticipantOut`, with the demographics typed at enrolment."""

    demographics: DemographicsOut | None = Field(
        description="Kept apart from the session data, in the JSON export too (not in the CSV "
        "exports, the paper's layout or the participant list); erasure deletes them. Null: "
        "none were given at enrolment."
    )
