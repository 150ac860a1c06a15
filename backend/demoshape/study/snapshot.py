"""A participant's derived session and the instruction in effect, as one value."""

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
    def timeless(self) -> bool:
        """Whether deriving the same records later gives the same snapshot.

        Only a familiarisation step in progress depends on the time (its time limit and the
        elapsed time it shows), and an active block waiting for its planner on the planner's
        solve; a derived block, questionnaire or end of session does not.
        """
        if self.instruction.planner_wait is not None:
            return False
        current = self.view.current
        return current is None or current.step.kind is not StepKind.FAMILIARISATION
