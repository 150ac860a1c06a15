"""A new demonstration's values, as the domain decides them from the session and the throw.

The store turns an :class:`Entry` into its row in one place (``store.rows``), whichever use
case made it: a throw, the re-entry of a corrected one, or an imported one. A value typed
for a throw is a field of ``records.Measurement`` (docs/design/adding-a-field.md); one the
domain decides is added to :class:`Entry` (or :class:`InstructionGiven`), the model and a migration.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from demoshape.study.errors import PlannerNotReadyError
from demoshape.study.instructions import Instruction
from demoshape.study.records import (
    MovedBy,
    RecordingLost,
    Throw,
    check_throw,
    classify,
    measured,
)
from demoshape.study.session import SessionView, check_accepts_throw
from demoshape.study.shapes import DemonstrationRecord
from demoshape.study.snapshot import SessionSnapshot
from demoshape.study.steps import Step, StepKind


@dataclass(frozen=True)
class InstructionGiven:
    """What the robot was told for a throw: the block's counts before it, the planner's aim
    (over two features ``target_interval`` is the cell, ``target_cell`` its two intervals)."""

    counts_before: tuple[int, ...] | None = None
    target_interval: int | None = None
    target_cell: tuple[int, int] | None = None
    robot_to_target_m: float | None = None
    base_offset_m: float | None = None
    planner_name: str | None = None
    planner_checksum: str | None = None
    planner_belief: Mapping[str, float] | None = None

    @classmethod
    def of_instruction(cls, instruction: Instruction, in_block: bool) -> InstructionGiven:
        """The decision an instruction carries (counts only for a block's throws)."""
        counts = instruction.counts if in_block and instruction.counts else None
        return cls(
            counts_before=counts,
            target_interval=instruction.target_interval,
            target_cell=instruction.target_cell,
            robot_to_target_m=instruction.robot_to_target_m,
            base_offset_m=instruction.base_offset_m,
            planner_name=instruction.planner_name,
            planner_checksum=instruction.planner_checksum,
            planner_belief=instruction.planner_belief,
        )

    @classmethod
    def of_record(cls, demo: DemonstrationRecord) -> InstructionGiven:
        """The decision a stored demonstration was made under."""
        return cls(
            counts_before=None if demo.counts_before is None else tuple(demo.counts_before),
            target_interval=demo.target_interval,
            target_cell=None if demo.target_cell is None else _pair(demo.target_cell),
            robot_to_target_m=demo.robot_to_target_m,
            base_offset_m=demo.base_offset_m,
            planner_name=demo.planner_name,
            planner_checksum=demo.planner_checksum,
            planner_belief=demo.planner_belief,
        )


def _pair(cell: Sequence[Any]) -> tuple[int, int]:
    return int(cell[0]), int(cell[1])


@dataclass(frozen=True)
class Entry:
    """A demonstration to store: its step, attempt, throw, classification and decision
    (``robot_base_position_y_m``: where the robot stood sideways, over two features;
    ``recording_lost``: why a recording under way for it broke, if one did;
    ``re_entered_from_step_index``: the step a refused entry it re-enters was typed under,
    when that is another step)."""

    step: Step
    attempt: int
    throw: Throw
    valid: bool
    interval: int | None
    robot_base_position_m: float
    decision: InstructionGiven
    robot_moved_by: MovedBy = MovedBy.UNCONFIRMED
    robot_base_position_y_m: float | None = None
    recording_lost: RecordingLost | None = None
    re_entered_from_step_index: int | None = None

    def measurement(self) -> dict[str, Any]:
        """The throw's :class:`~demoshape.study.records.Measurement` as stored, by field name:
        as typed, with where the robot stood (the instructed position unless it said not)."""
        placed = {
            "robot_base_position_m": self.robot_base_position_m,
            "robot_base_position_y_m": self.robot_base_position_y_m,
        }
        return measured(self.throw) | placed


def throw_entry(snapshot: SessionSnapshot, throw: Throw) -> Entry:
    """A throw in the session's current familiarisation step or block, where the robot stood
    (the instructed position unless the throw says otherwise); refused when the session does
    not accept one, the protocol finds it implausible or an active block waits for its
    planner (:class:`PlannerNotReadyError`)."""
    view = snapshot.view
    check_throw(view.protocol, throw)
    current = check_accepts_throw(view)
    instruction = snapshot.instruction
    if instruction.planner_wait is not None:
        raise PlannerNotReadyError(instruction.planner_wait)
    base = instruction.base_position_m
    placed = base if throw.robot_base_position_m is None else throw.robot_base_position_m
    placed_y = throw.robot_base_position_y_m
    valid, interval = classify(view.protocol, throw.landing_distance_m, throw.lateral_offset_m)
    return Entry(
        step=current.step,
        attempt=current.attempts + 1,
        throw=throw,
        valid=valid,
        interval=interval,
        robot_base_position_m=float(placed if placed is not None else 0.0),
        decision=InstructionGiven.of_instruction(instruction, current.step.kind is StepKind.BLOCK),
        robot_base_position_y_m=instruction.base_position_y_m if placed_y is None else placed_y,
    )


def replacement_entry(view: SessionView, original: DemonstrationRecord, throw: Throw) -> Entry:
    """The re-entry of a voided demonstration: its step and decision, the new measurement."""
    check_throw(view.protocol, throw)
    valid, interval = classify(view.protocol, throw.landing_distance_m, throw.lateral_offset_m)
    status = view.steps[original.step_index]
    placed, placed_y = throw.robot_base_position_m, throw.robot_base_position_y_m
    # A re-entry of the same throw keeps its traces.
    lost, typed_in = original.recording_lost, original.re_entered_from_step_index
    return Entry(
        step=status.step,
        attempt=sum(1 for d in view.demonstrations if d.step_index == original.step_index) + 1,
        throw=throw,
        valid=valid,
        interval=interval,
        robot_base_position_m=original.robot_base_position_m if placed is None else placed,
        decision=InstructionGiven.of_record(original),
        robot_moved_by=MovedBy(original.robot_moved_by),
        robot_base_position_y_m=original.robot_base_position_y_m if placed_y is None else placed_y,
        recording_lost=None if lost is None else RecordingLost(lost),
        re_entered_from_step_index=typed_in,
    )
