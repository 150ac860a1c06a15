"""Writes through the records cache: what a context answers from it is what the database holds.

Every session write appends to the cached records and caches the session derived from them;
another context over the same database (another process) sees nothing of that cache, so it
must derive exactly the same session from the rows.
"""

from __future__ import annotations

from collections.abc import Callable

from demoshape.services import demonstrations, enrolment, session_events, sessions, studies
from demoshape.services.context import ServiceContext
from demoshape.services.enrolment import OrderOverride
from demoshape.study.protocol import paper_ballthrow
from demoshape.study.records import Throw
from demoshape.study.snapshot import SessionSnapshot


def _participant(context: ServiceContext) -> int:
    study = studies.create_study(context, paper_ballthrow())
    override = OrderOverride(("active", "natural"), ("forward", "backward"), "cache test")
    return enrolment.enrol(context, study.id, override).id


def _summary(snapshot: SessionSnapshot) -> tuple[object, ...]:
    view = snapshot.view
    return (
        snapshot.participant.lock_version,
        view.state,
        None if view.current is None else view.current.step.index,
        tuple((s.complete, s.valid, s.attempts) for s in view.steps),
        tuple((d.id, d.interval, d.voided_at is None) for d in view.demonstrations),
        snapshot.instruction,
    )


def test_every_kind_of_write_leaves_the_session_the_database_gives(
    context: ServiceContext, fresh: Callable[[], ServiceContext]
) -> None:
    pid = _participant(context)
    steps: list[Callable[[], object]] = [
        lambda: demonstrations.record(context, pid, Throw(1.0)),
        lambda: demonstrations.record(context, pid, Throw(2.0)),  # outside the valid area
        lambda: session_events.pause(context, pid, "a break"),
        lambda: session_events.resume(context, pid, None),
        lambda: session_events.end_familiarisation(context, pid, "enough practice"),
    ]
    steps += [
        lambda d=d: demonstrations.record(context, pid, Throw(d)) for d in (0.4, 0.7, 1.4, 0.9)
    ]
    for step in steps:
        step()
        assert _summary(sessions.session(context, pid)) == _summary(sessions.session(fresh(), pid))
    last = sessions.session(context, pid).view.demonstrations[-1]
    demonstrations.correct(context, pid, last.id, "misread the tape", Throw(1.1))
    assert _summary(sessions.session(context, pid)) == _summary(sessions.session(fresh(), pid))


def test_a_write_by_another_process_is_seen_and_builds_on(
    context: ServiceContext, fresh: Callable[[], ServiceContext]
) -> None:
    pid = _participant(context)
    session_events.end_familiarisation(context, pid, None)
    demonstrations.record(context, pid, Throw(0.5))
    other = fresh()
    demonstrations.record(other, pid, Throw(0.7))
    session_events.pause(other, pid, None)
    # This context's cache is one version behind: it must read the rows, not answer from it.
    assert sessions.session(context, pid).view.state.value == "paused"
    session_events.resume(other, pid, None)
    recorded = demonstrations.record(context, pid, Throw(0.9))
    assert recorded.demonstration.attempt == 3
    assert _summary(recorded.snapshot) == _summary(sessions.session(fresh(), pid))


def test_cached_sessions_are_never_changed_by_later_writes(context: ServiceContext) -> None:
    pid = _participant(context)
    session_events.end_familiarisation(context, pid, None)
    before = sessions.session(context, pid)
    version, throws = before.participant.lock_version, len(before.view.demonstrations)
    demonstrations.record(context, pid, Throw(0.5))
    session_events.pause(context, pid, None)
    assert before.participant.lock_version == version
    assert len(before.view.demonstrations) == throws
    assert sessions.session(context, pid).participant.lock_version == version + 2
