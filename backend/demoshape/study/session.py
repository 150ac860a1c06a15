"""The session's state, derived from what the database holds (so a restart resumes exactly).

A step is complete when: familiarisation, its rule is met (a run of valid practice throws, or
the time limit since the first practice throw) or the experimenter ended it; a block, it holds
the protocol's number of valid, non-voided demonstrations; the questionnaire, it was submitted.
The current step is the first incomplete one. Pause and withdraw are appended events.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from datetime import datetime
from enum import StrEnum

from demoshape.store.models import Demonstration, Participant, SessionEvent
from demoshape.study.protocol import Protocol
from demoshape.study.steps import Step, StepKind, plan_steps


class State(StrEnum):
    """The session's state as the experimenter sees it."""

    FAMILIARISATION = "familiarisation"
    BLOCK = "block"
    QUESTIONNAIRE = "questionnaire"
    PAUSED = "paused"
    DONE = "done"
    WITHDRAWN = "withdrawn"


class EventKind(StrEnum):
    """Kinds of appended session events."""

    PAUSE = "pause"
    RESUME = "resume"
    WITHDRAW = "withdraw"
    FAMILIARISATION_ENDED = "familiarisation_ended"


class FamiliarisationEnd(StrEnum):
    """Why a familiarisation step ended."""

    RULE = "consecutive_valid"
    TIME_LIMIT = "time_limit"
    EXPERIMENTER = "experimenter"


@dataclass(frozen=True)
class FamiliarisationStatus:
    """Progress of a familiarisation step against its rule."""

    throws: int
    consecutive_valid: int
    needed: int
    started_at: datetime | None
    elapsed_s: float
    time_limit_s: float
    ended: FamiliarisationEnd | None


@dataclass(frozen=True)
class StepStatus:
    """One step with its progress."""

    step: Step
    complete: bool
    valid: int
    attempts: int
    familiarisation: FamiliarisationStatus | None


@dataclass(frozen=True)
class SessionView:
    """Everything the session's state is derived from, and the state itself.

    ``live`` holds each step's non-voided demonstrations in order, by step index.
    """

    protocol: Protocol
    steps: tuple[StepStatus, ...]
    current: StepStatus | None
    state: State
    robot_base_position_m: float
    demonstrations: tuple[Demonstration, ...]
    live: Mapping[int, tuple[Demonstration, ...]]

    def counts(self, step: Step) -> tuple[int, ...]:
        """Valid, non-voided demonstrations per interval in ``step``."""
        counts = [0] * self.protocol.binning().n_bins
        for demo in self.live.get(step.index, ()):
            if demo.valid:
                counts[int(demo.interval or 0)] += 1
        return tuple(counts)

    def records_after(self, step_index: int) -> bool:
        """Whether any demonstration lies in a step after ``step_index``."""
        return any(demo.step_index > step_index for demo in self.demonstrations)


def _familiarisation(
    protocol: Protocol,
    throws: Sequence[Demonstration],
    ended_by_experimenter: bool,
    now: datetime,
) -> FamiliarisationStatus:
    rule = protocol.familiarisation
    run = best = 0
    for demo in throws:
        run = run + 1 if demo.valid else 0
        best = max(best, run)
    started = throws[0].created_at if throws else None
    elapsed = (now - started).total_seconds() if started else 0.0
    ended: FamiliarisationEnd | None = None
    if best >= rule.consecutive_valid:
        ended = FamiliarisationEnd.RULE
    elif ended_by_experimenter:
        ended = FamiliarisationEnd.EXPERIMENTER
    elif started is not None and elapsed >= rule.time_limit_s:
        ended = FamiliarisationEnd.TIME_LIMIT
    return FamiliarisationStatus(
        throws=len(throws),
        consecutive_valid=run,
        needed=rule.consecutive_valid,
        started_at=started,
        elapsed_s=elapsed,
        time_limit_s=rule.time_limit_s,
        ended=ended,
    )


def derive(
    protocol: Protocol,
    participant: Participant,
    demonstrations: Sequence[Demonstration],
    events: Sequence[SessionEvent],
    questionnaire_submitted: bool,
    now: datetime,
) -> SessionView:
    """The session's state from the participant's records (ordered by id)."""
    steps = plan_steps(protocol, participant.condition_order, participant.task_order)
    # One pass over the records (a request derives the session twice, each time from all of it).
    live_by_step: dict[int, list[Demonstration]] = {}
    for demo in demonstrations:
        if demo.voided_at is None:
            live_by_step.setdefault(demo.step_index, []).append(demo)
    ended_steps = {e.step_index for e in events if e.kind == EventKind.FAMILIARISATION_ENDED}
    statuses: list[StepStatus] = []
    for step in steps:
        live = live_by_step.get(step.index, [])
        valid = sum(1 for d in live if d.valid)
        fam: FamiliarisationStatus | None = None
        if step.kind is StepKind.FAMILIARISATION:
            fam = _familiarisation(protocol, live, step.index in ended_steps, now)
            complete = fam.ended is not None
        elif step.kind is StepKind.BLOCK:
            complete = valid >= protocol.demonstrations_per_block
        else:
            complete = questionnaire_submitted
        statuses.append(StepStatus(step, complete, valid, len(live), fam))
    current = next((s for s in statuses if not s.complete), None)
    paused = False
    withdrawn = False
    for event in events:
        if event.kind == EventKind.PAUSE:
            paused = True
        elif event.kind == EventKind.RESUME:
            paused = False
        elif event.kind == EventKind.WITHDRAW:
            withdrawn = True
    if withdrawn:
        state = State.WITHDRAWN
    elif current is None:
        state = State.DONE
    elif paused:
        state = State.PAUSED
    else:
        state = State(current.step.kind.value)
    base = (
        demonstrations[-1].robot_base_position_m
        if demonstrations
        else protocol.geometry.natural_base_x
    )
    return SessionView(
        protocol=protocol,
        steps=tuple(statuses),
        current=current,
        state=state,
        robot_base_position_m=base,
        demonstrations=tuple(demonstrations),
        live={index: tuple(live) for index, live in live_by_step.items()},
    )
