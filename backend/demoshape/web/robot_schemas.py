"""The station's robot as a session shows it and as attached to the station.

The station's robot as a session shows it, how a throw's robot got to its position, why
its recording was lost, and the robot attached to the station.
"""

from __future__ import annotations

from typing import Literal

from pydantic import BaseModel, Field

from demoshape.station.attachment import ADDRESS_PATTERN

MovedByOut = Literal["robot", "manual", "unconfirmed"]
RecordingLostOut = Literal["connection", "detached", "taken_over", "restarted"]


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
    recording: Literal["none", "recording", "recorded", "lost"] = Field(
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


class RobotAddressIn(BaseModel):
    """The robot to attach to the station: its address only (a ``tcps`` robot's user and
    password are the server's settings, never sent)."""

    url: str = Field(
        min_length=1,
        max_length=300,
        description="``tcp://HOST:PORT`` (NAOqi 2.5, port 9559) or ``tcps://HOST:PORT`` "
        "(NAOqi 2.9, port 9503), without a user or password.",
        examples=["tcp://192.0.2.10:9559"],
        json_schema_extra={"pattern": ADDRESS_PATTERN},
    )


class StationRobotOut(BaseModel):
    """The robot attached to the station (the server's one process holds its connection)."""

    url: str | None = Field(description="Its address (null: no robot attached).")
    state: (
        Literal[
            "disconnected",
            "connecting",
            "connected",
            "moving",
            "recording",
            "playing",
            "unavailable",
        ]
        | None
    ) = Field(description="What the adapter last saw (null: no robot attached).")
