"""A participant's derived session and the instruction in effect, as one value.

Its version is the participant's lock version (advanced by every write) plus the steps only
the time has ended since the last write (:attr:`SessionView.unrecorded_time_limits`): the
version a station sees changes when a time limit ends a step, although nobody wrote. The next
write records those ends and advances the lock version past them, so the version stays what
it was shown as until then and a write still advances it by exactly one.
"""

from __future__ import annotations

from dataclasses import dataclass

from demoshape.study.instructions import Instruction
from demoshape.study.session import SessionView
from demoshape.study.shapes import ParticipantRecord
from demoshape.study.steps import StepKind


@dataclass(frozen=True)
class SessionSnapshot:
    """A participant, their derived session and the instruction in effect."""

    participant: ParticipantRecord
    view: SessionView
    instruction: Instruction

    @property
    def version(self) -> int:
        """The session's version as a station sees it (its ``ETag``): see the module docstring."""
        return self.participant.lock_version + len(self.view.unrecorded_time_limits)

    @property
    def timeless(self) -> bool:
        """Whether deriving the same records later gives the same snapshot.

        A familiarisation step in progress depends on the time (its time limit and the elapsed
        time it shows), and so does a step only the time has ended (a clock stepped back would
        undo it until a write records the end), and an active block waiting for its planner on
        the planner's solve; a block, questionnaire or end of session derived from recorded
        ends does not.
        """
        if self.view.unrecorded_time_limits or self.instruction.planner_wait is not None:
            return False
        current = self.view.current
        return current is None or current.step.kind is not StepKind.FAMILIARISATION
