"""The station's robot as a session shows it, and how a throw's robot got to its position."""

from __future__ import annotations

from typing import Literal

from pydantic import BaseModel, Field

MovedByOut = Literal["robot", "manual", "unconfirmed"]


class RobotOut(BaseModel):
    """The attached robot as it last reported itself; read apart from the session's
    records, so it changes without changing the session's version."""

    state: Literal["moving", "arrived", "connected", "unavailable"] = Field(
        description="``moving`` from the answer that gives a new position until arrival; "
        "``arrived`` standing at the current instruction's position; ``connected`` with "
        "nothing of this session's to follow (or a failed move: see ``problem``); "
        "``unavailable`` when the connection is lost (the server reconnects by itself)."
    )
    base_position_m: float | None = Field(
        description="The base's x in the room as the robot reports it (null: unavailable)."
    )
    problem: str | None = Field(
        default=None, description="Why the robot did not reach the instructed position."
    )
    recording: Literal["none", "recording", "recorded"] = Field(
        default="none",
        description="The kinesthetic recording: ``recording`` under way (the arm is "
        "compliant); ``recorded``, kept for this session's next throw, which stores it; "
        "``none``.",
    )
