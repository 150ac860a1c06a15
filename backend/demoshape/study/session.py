"""The session's state, derived from what the database holds (so a restart resumes exactly).

A step is complete when: familiarisation, its rule is met (a run of valid practice throws, or
the time limit since the first practice throw) or the experimenter ended it; a block, it holds
the protocol's number of valid, non-voided demonstrations; the questionnaire, it was submitted.
The current step is the first incomplete one. Pause and withdraw are appended events.

A time limit ends its step with nobody writing, on the wall clock: the step the records show
then depends on the time, until the next write records that end as an event
(``unrecorded_time_limits`` names such steps; the session's version counts them, see
:mod:`snapshot`). Recorded, the end holds whatever the clock does later. Elapsed time is never
less than the step's throws show, so a clock stepped back shows no negative time (and does not
restart a step), at the price of standing still until the clock passes its last throw again.

The guards at the end say which steps a derived session allows (a throw, an event, a
correction, the questionnaire); the use cases call them before they write anything.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from datetime import datetime
from enum import StrEnum

from demoshape.core.reward import deviation
from demoshape.study.errors import StateConflictError
from demoshape.study.protocol import Protocol
from demoshape.study.protocol_parts import Questionnaire
from demoshape.study.shapes import DemonstrationRecord, ParticipantRecord, SessionEventRecord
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
    FAMILIARISATION_TIMED_OUT = "familiarisation_timed_out"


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
    """One step with its progress; a block's valid demonstrations per interval in ``counts``
    and, against the protocol's target, their e_dev (eq. 6) in ``deviation``."""

    step: Step
    complete: bool
    valid: int
    attempts: int
    familiarisation: FamiliarisationStatus | None
    counts: tuple[int, ...] | None = None
    deviation: float | None = None


@dataclass(frozen=True)
class SessionView:
    """Everything the session's state is derived from, and the state itself.

    ``live`` holds each step's non-voided demonstrations in order, by step index;
    ``robot_base_position_y_m`` is set for a protocol over two features;
    ``unrecorded_time_limits`` the familiarisation steps only the time has ended so far (their
    time limit passed and no write recorded it yet).
    """

    protocol: Protocol
    steps: tuple[StepStatus, ...]
    current: StepStatus | None
    state: State
    robot_base_position_m: float
    demonstrations: tuple[DemonstrationRecord, ...]
    live: Mapping[int, tuple[DemonstrationRecord, ...]]
    robot_base_position_y_m: float | None = None
    unrecorded_time_limits: tuple[int, ...] = ()

    def counts(self, step: Step) -> tuple[int, ...]:
        """Valid, non-voided demonstrations per interval (or cell) in ``step``."""
        counts = [0] * self.protocol.n_cells
        for demo in self.live.get(step.index, ()):
            if demo.valid:
                counts[int(demo.interval or 0)] += 1
        return tuple(counts)

    def records_after(self, step_index: int) -> bool:
        """Whether any demonstration lies in a step after ``step_index``."""
        return any(demo.step_index > step_index for demo in self.demonstrations)


@dataclass(frozen=True)
class _RecordedEnds:
    """The recorded ends of a familiarisation step: by the experimenter, by its time limit."""

    by_experimenter: bool
    timed_out: bool


def _elapsed_s(throws: Sequence[DemonstrationRecord], now: datetime) -> float:
    """Seconds since the first throw: at least as long as the throws show (never negative)."""
    if not throws:
        return 0.0
    started = throws[0].created_at
    latest = max(max(demo.created_at for demo in throws), now)
    return max(0.0, (latest - started).total_seconds())


def _familiarisation(
    protocol: Protocol,
    throws: Sequence[DemonstrationRecord],
    ends: _RecordedEnds,
    now: datetime,
) -> FamiliarisationStatus:
    rule = protocol.familiarisation
    run = best = 0
    for demo in throws:
        run = run + 1 if demo.valid else 0
        best = max(best, run)
    started = throws[0].created_at if throws else None
    elapsed = _elapsed_s(throws, now)
    ended: FamiliarisationEnd | None = None
    if best >= rule.consecutive_valid:
        ended = FamiliarisationEnd.RULE
    elif ends.by_experimenter:
        ended = FamiliarisationEnd.EXPERIMENTER
    elif ends.timed_out or (started is not None and elapsed >= rule.time_limit_s):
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
    participant: ParticipantRecord,
    demonstrations: Sequence[DemonstrationRecord],
    events: Sequence[SessionEventRecord],
    questionnaire_submitted: bool,
    now: datetime,
) -> SessionView:
    """The session's state from the participant's records (ordered by id)."""
    steps = plan_steps(protocol, participant.condition_order, participant.task_order)
    # One pass over the records (a request derives the session twice, each time from all of it).
    live_by_step: dict[int, list[DemonstrationRecord]] = {}
    for demo in demonstrations:
        if demo.voided_at is None:
            live_by_step.setdefault(demo.step_index, []).append(demo)
    ended = {e.step_index for e in events if e.kind == EventKind.FAMILIARISATION_ENDED}
    timed_out = {e.step_index for e in events if e.kind == EventKind.FAMILIARISATION_TIMED_OUT}
    statuses = tuple(
        _status(
            protocol,
            step,
            live_by_step.get(step.index, []),
            _RecordedEnds(step.index in ended, step.index in timed_out),
            questionnaire_submitted,
            now,
        )
        for step in steps
    )
    current = next((s for s in statuses if not s.complete), None)
    base = (
        demonstrations[-1].robot_base_position_m
        if demonstrations
        else protocol.geometry.natural_base_x
    )
    return SessionView(
        protocol=protocol,
        steps=statuses,
        current=current,
        state=_state(current, events),
        robot_base_position_m=base,
        demonstrations=tuple(demonstrations),
        live={index: tuple(live) for index, live in live_by_step.items()},
        robot_base_position_y_m=_base_y(protocol, demonstrations),
        unrecorded_time_limits=tuple(
            s.step.index
            for s in statuses
            if s.familiarisation is not None
            and s.familiarisation.ended is FamiliarisationEnd.TIME_LIMIT
            and s.step.index not in timed_out
        ),
    )


def _base_y(protocol: Protocol, demonstrations: Sequence[DemonstrationRecord]) -> float | None:
    """Where the robot stands sideways: at the last throw, else its natural y (two features)."""
    if protocol.lateral is None:
        return None
    last = demonstrations[-1].robot_base_position_y_m if demonstrations else None
    return protocol.geometry.base_y if last is None else last


def _status(
    protocol: Protocol,
    step: Step,
    live: Sequence[DemonstrationRecord],
    ends: _RecordedEnds,
    questionnaire_submitted: bool,
    now: datetime,
) -> StepStatus:
    """One step's progress from its live demonstrations (see the module docstring)."""
    valid = sum(1 for d in live if d.valid)
    if step.kind is StepKind.FAMILIARISATION:
        fam = _familiarisation(protocol, live, ends, now)
        return StepStatus(step, fam.ended is not None, valid, len(live), fam)
    if step.kind is StepKind.BLOCK:
        counts = block_counts(protocol, live)
        e_dev = float(deviation(counts, protocol.target_counts()))
        complete = valid >= protocol.demonstrations_per_block
        return StepStatus(step, complete, valid, len(live), None, counts, e_dev)
    return StepStatus(step, questionnaire_submitted, valid, len(live), None)


def block_counts(protocol: Protocol, live: Sequence[DemonstrationRecord]) -> tuple[int, ...]:
    """n_T: a block's valid, non-voided demonstrations per interval of the protocol's feature
    (over two features: per cell, row-major)."""
    counts = [0] * protocol.n_cells
    for demo in live:
        if demo.valid and demo.interval is not None:
            counts[demo.interval] += 1
    return tuple(counts)


def _state(current: StepStatus | None, events: Sequence[SessionEventRecord]) -> State:
    """Withdrawn, done, paused (by the latest pause or resume) or the current step's kind."""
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
        return State.WITHDRAWN
    if current is None:
        return State.DONE
    if paused:
        return State.PAUSED
    return State(current.step.kind.value)


# -- guards: which steps a derived session allows ------------------------------------------


def check_open(view: SessionView) -> None:
    """Refuse any step of a withdrawn or paused session (:class:`StateConflictError`)."""
    if view.state is State.WITHDRAWN:
        raise StateConflictError("the participant has withdrawn")
    if view.state is State.PAUSED:
        raise StateConflictError("the session is paused; resume it first")


def check_accepts_throw(view: SessionView) -> StepStatus:
    """The step a throw would be stored in: a familiarisation step or a block in progress."""
    check_open(view)
    current = view.current
    if current is None or current.step.kind is StepKind.QUESTIONNAIRE:
        raise StateConflictError(f"the session is in {view.state.value}; no throws now")
    return current


_EVENT_ALLOWED = {
    EventKind.PAUSE: lambda state: state not in (State.PAUSED, State.DONE, State.WITHDRAWN),
    EventKind.RESUME: lambda state: state is State.PAUSED,
    EventKind.WITHDRAW: lambda state: state not in (State.DONE, State.WITHDRAWN),
}


def check_event(view: SessionView, kind: EventKind) -> int:
    """Refuse an event the session's state does not allow; the step index it is recorded at."""
    if kind is EventKind.FAMILIARISATION_ENDED:
        if view.state is not State.FAMILIARISATION:
            raise StateConflictError(f"the session is in {view.state.value}, not familiarisation")
    elif not _EVENT_ALLOWED[kind](view.state):
        raise StateConflictError(f"cannot {kind.value} a session in {view.state.value}")
    return view.current.step.index if view.current is not None else len(view.steps)


def check_correctable(
    view: SessionView, demonstration_id: int, questionnaire_submitted: bool
) -> DemonstrationRecord | None:
    """The demonstration to void (``None``: not the participant's), if it may be corrected:
    not voided yet, and no later step has entries (throws, or the submitted questionnaire)."""
    check_open(view)
    original = next((d for d in view.demonstrations if d.id == demonstration_id), None)
    if original is None:
        return None
    if original.voided_at is not None:
        raise StateConflictError("this demonstration is already voided")
    answered_after = questionnaire_submitted and any(
        s.step.kind is StepKind.QUESTIONNAIRE and s.step.index > original.step_index
        for s in view.steps
    )
    if view.records_after(original.step_index) or answered_after:
        raise StateConflictError("later steps have entries; it can no longer be corrected")
    return original


def check_questionnaire_open(view: SessionView, submitted: bool) -> Questionnaire:
    """The questionnaire to answer; refuses a second submission, or one while the session is
    not at its questionnaire."""
    if submitted:
        raise StateConflictError("the questionnaire was already submitted")
    questionnaire = view.protocol.questionnaire
    if questionnaire is None or view.state is not State.QUESTIONNAIRE:
        raise StateConflictError(
            f"the session is in {view.state.value}; the questionnaire is not open"
        )
    return questionnaire
