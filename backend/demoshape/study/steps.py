"""The ordered steps of a participant's session, from the protocol and their orders.

Conditions come one after the other; within each, the tasks in the participant's task order.
A familiarisation step precedes each task's first block, and the questionnaire follows the
``after_condition``-th condition (paper §IV-B.5).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from enum import StrEnum
from functools import cache

from demoshape.study.protocol import Protocol


class StepKind(StrEnum):
    """What a step asks of the participant."""

    FAMILIARISATION = "familiarisation"
    BLOCK = "block"
    QUESTIONNAIRE = "questionnaire"


@dataclass(frozen=True)
class Step:
    """One step; ``task`` is set for familiarisation and blocks, ``condition`` for blocks."""

    index: int
    kind: StepKind
    task: str | None = None
    condition: str | None = None


def plan_steps(
    protocol: Protocol, condition_order: Sequence[str], task_order: Sequence[str]
) -> tuple[Step, ...]:
    """Every step of the session, in order."""
    questionnaire = protocol.questionnaire
    after = None if questionnaire is None else questionnaire.after_condition
    return _steps(after, tuple(condition_order), tuple(task_order))


@cache
def _steps(
    questionnaire_after: int | None, condition_order: tuple[str, ...], task_order: tuple[str, ...]
) -> tuple[Step, ...]:
    # Cached: every derivation of a session plans its steps, from these three alone.
    kinds: list[tuple[StepKind, str | None, str | None]] = []
    practised: set[str] = set()
    for position, condition in enumerate(condition_order, start=1):
        for task in task_order:
            if task not in practised:
                kinds.append((StepKind.FAMILIARISATION, task, None))
                practised.add(task)
            kinds.append((StepKind.BLOCK, task, condition))
        if questionnaire_after == position:
            kinds.append((StepKind.QUESTIONNAIRE, None, None))
    return tuple(Step(i, kind, task, cond) for i, (kind, task, cond) in enumerate(kinds))
