"""One walk of a participant's session by a simulated station, over any way of reaching the server.

``simulate-study`` walks sessions through the REST API and the BC experiment through the use
cases in-process; both take the same steps here (answer the questionnaire, end a
familiarisation after enough practice, throw in a step that takes throws, wait for a planner
being solved), so a change to how a simulated station behaves is made once. The price is a
small protocol each way implements, and that a station's own refusals (an API error, a
domain error) pass through unchanged.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

THROWING_STATES = ("familiarisation", "block")


class SessionStuckError(RuntimeError):
    """The session cannot go on: a state a simulated station cannot act in, or too many throws."""


@dataclass(frozen=True)
class WalkLimits:
    """Practice throws after which a familiarisation is ended, and the throws a session may
    take before it counts as stuck."""

    practice: int
    throws: int


class SimulatedStation(Protocol):
    """What a walk needs of one participant's session; every action leaves the station
    holding the session as it is after it."""

    def state(self) -> str:
        """The session's state now (``done`` ends the walk)."""
        ...

    def waiting_for_planner(self) -> bool:
        """Whether the next instruction waits for its planner; if so the station has waited
        and read the session again."""
        ...

    def answer_questionnaire(self) -> None:
        """Answer the participant's questionnaire."""
        ...

    def end_familiarisation(self) -> None:
        """End the familiarisation step as the experimenter would."""
        ...

    def throw(self, index: int) -> None:
        """Make and submit the session's ``index``-th throw (counting from 0)."""
        ...


def walk_session(station: SimulatedStation, limits: WalkLimits) -> int:
    """Walk the session to its end; returns the throws submitted.

    Raises :class:`SessionStuckError` in a state the walk cannot act in, or once the session
    has taken ``limits.throws`` throws without ending.
    """
    throws = practice = 0
    while (state := station.state()) != "done":
        if station.waiting_for_planner():
            continue
        if state == "questionnaire":
            station.answer_questionnaire()
        elif state == "familiarisation" and practice >= limits.practice:
            station.end_familiarisation()
            practice = 0
        elif state in THROWING_STATES:
            if throws >= limits.throws:
                raise SessionStuckError(f"the session never finished ({throws} throws)")
            station.throw(throws)
            throws += 1
            practice = practice + 1 if state == "familiarisation" else 0
        else:
            raise SessionStuckError(f"the session is {state}; cannot continue")
    return throws
