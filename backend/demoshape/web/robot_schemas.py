"""The robot as a session shows it: its state, how a throw's robot got there, a lost recording.

The robot attached to the station (its address and state) is ``web.routes.station``'s.
"""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import BaseModel, Field

from demoshape.station.orders import Recording
from demoshape.study.records import MovedBy, RecordingLost
from demoshape.web.json_types import inline_enum

MovedByOut = Annotated[str, inline_enum(MovedBy)]
RecordingLostOut = Annotated[str, inline_enum(RecordingLost)]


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
    base_position_y_m: float | None = Field(
        default=None,
        description="Over two features: the base's y in the room (+ its left) as the robot "
        "reports it (null: unavailable, or a protocol over one feature).",
    )
    problem: str | None = Field(
        default=None, description="Why the robot did not reach the instructed position."
    )
    recording: Recording = Field(
        default="none",
        description="The kinesthetic recording: ``recording`` under way (the arm is "
        "compliant); ``recorded``, kept for this session's next throw, which stores it; "
        "``lost`` with the robot's connection or to another session taking the robot over "
        "or recording over it (the throw after it is stored without a trajectory, saying why "
        "in its ``recording_lost``; after a lost connection the stiffness is restored when "
        "the server reconnects; shown until the next recording starts, one recorded over "
        "only until the session's next write); ``none``. A server restarted forgets what it "
        "held: the throw then says ``restarted``.",
    )
