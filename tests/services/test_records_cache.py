"""Writes through the records cache: what a context answers from it is what the database holds.

Every session write appends to the cached records and caches the session derived from them;
another context over the same database (another process) sees nothing of that cache, so it
must derive exactly the same session from the rows.
"""

from __future__ import annotations

from collections.abc import Callable

import pytest
from sqlalchemy import inspect

from demoshape.services import demonstrations, enrolment, session_events, sessions, studies
from demoshape.services.context import ServiceContext
from demoshape.services.enrolment import OrderOverride
from demoshape.services.records_cache import RecordsCache
from demoshape.study.protocol import paper_ballthrow
from demoshape.study.records import Throw
from demoshape.study.snapshot import SessionSnapshot
from support.clocks import Seconds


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


def _trajectory(offset: float) -> tuple[tuple[float, ...], ...]:
    return tuple(tuple(offset + row + column / 10 for column in range(6)) for row in range(30))


def test_a_cached_throw_keeps_no_trajectory_and_the_database_keeps_it(
    context: ServiceContext,
) -> None:
    pid = _participant(context)
    joints, hands = _trajectory(0.0), _trajectory(100.0)
    recorded = demonstrations.record(context, pid, Throw(1.0, joints=joints, hand_poses=hands))
    version = recorded.snapshot.participant.lock_version
    cached = context.records.get(pid, version)
    assert cached is not None
    assert {"joints", "hand_poses"} <= inspect(cached.demonstrations[-1]).unloaded
    assert sessions.joints(context, recorded.demonstration.id) == joints


def test_participants_nobody_touched_for_a_while_leave_the_cache(
    context: ServiceContext, fresh: Callable[[], ServiceContext]
) -> None:
    seconds = Seconds()
    context.records = RecordsCache(idle_s=120, clock=seconds)
    first, second = _participant(context), _participant(context)
    demonstrations.record(context, first, Throw(1.0))
    seconds.now += 100
    demonstrations.record(context, second, Throw(1.0))
    assert len(context.records) == 2
    seconds.now += 20  # the first idle for 120 s: gone at the next use of the cache
    assert sessions.session(context, second).view.demonstrations
    assert len(context.records) == 1
    assert _summary(sessions.session(context, first)) == _summary(sessions.session(fresh(), first))
    assert len(context.records) == 2


def test_the_cache_holds_at_most_its_rows_the_least_recently_used_going_first(
    context: ServiceContext, fresh: Callable[[], ServiceContext]
) -> None:
    context.records = RecordsCache(max_rows=12)
    pids = [_participant(context) for _ in range(4)]
    for pid in pids:
        for distance in (0.5, 0.9):
            demonstrations.record(context, pid, Throw(distance))
            assert context.records.rows <= 12
    # 3 rows each (the participant and two throws): the 4 fit; one more throw drops the oldest.
    assert len(context.records) == 4
    sessions.session(context, pids[0])  # used again: the second is the least recently used now
    demonstrations.record(context, pids[3], Throw(1.0))
    assert context.records.rows <= 12
    reader = fresh()
    versions = {pid: sessions.session(reader, pid).participant.lock_version for pid in pids}
    kept = {p for p, version in versions.items() if context.records.get(p, version) is not None}
    assert kept == {pids[0], pids[2], pids[3]}


@pytest.mark.parametrize("max_rows", [1, 5])
def test_sessions_are_the_same_whatever_the_cache_drops(
    context: ServiceContext, fresh: Callable[[], ServiceContext], max_rows: int
) -> None:
    context.records = RecordsCache(max_rows=max_rows)
    pid = _participant(context)
    for step in (
        lambda: demonstrations.record(context, pid, Throw(1.0)),
        lambda: session_events.pause(context, pid, "a break"),
        lambda: session_events.resume(context, pid, None),
        lambda: session_events.end_familiarisation(context, pid, None),
        lambda: demonstrations.record(context, pid, Throw(0.7)),
        lambda: demonstrations.record(context, pid, Throw(1.2)),
    ):
        step()
        assert context.records.rows <= max_rows
        assert _summary(sessions.session(context, pid)) == _summary(sessions.session(fresh(), pid))
