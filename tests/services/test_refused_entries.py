"""Refused entries in the use cases: kept without touching the session, closed exactly once
(a re-entry and a dismissal raced from two stations: one wins), the re-entry's throw stored
with the refusal's closing or not at all."""

from __future__ import annotations

import threading
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor
from datetime import UTC, datetime
from functools import partial
from typing import Any

import pytest

from demoshape.services import demonstrations, enrolment, refused_entries, sessions, studies
from demoshape.services.context import ServiceContext
from demoshape.services.refused_entries import Refusal
from demoshape.study.errors import InvalidInputError, NotFoundError, StateConflictError
from demoshape.study.protocol import paper_ballthrow
from demoshape.study.records import Throw


def _participant(context: ServiceContext) -> int:
    study = studies.create_study(context, paper_ballthrow())
    return enrolment.enrol(context, study.id).id


def _refusal(key: str = "k1", status: int = 412) -> Refusal:
    return Refusal(
        key=key,
        landing_distance_m=0.7,
        robot_base_position_m=0.35,
        instruction={"state": "block", "step_index": 1, "base_position_m": 0.35},
        station="A",
        status=status,
        reason="another station acted first",
        typed_at=datetime(2026, 12, 16, 10, 0, tzinfo=UTC),
    )


def _race(calls: list[Callable[[], Any]]) -> list[Any]:
    """Run ``calls`` at once (a barrier, then each): their results or the errors they raised."""
    barrier = threading.Barrier(len(calls))

    def run(call: Callable[[], Any]) -> Any:
        barrier.wait()
        try:
            return call()
        except Exception as error:  # the outcome under test
            return error

    with ThreadPoolExecutor(len(calls)) as pool:
        return list(pool.map(run, calls))


def test_recording_keeps_the_session_as_it_was(context: ServiceContext) -> None:
    pid = _participant(context)
    before = sessions.session(context, pid).participant.lock_version
    first = refused_entries.record(context, pid, _refusal())
    again = refused_entries.record(context, pid, _refusal())
    assert (first.replayed, again.replayed) == (False, True)
    assert again.entry.id == first.entry.id
    assert [e.id for e in refused_entries.open_entries(context, pid)] == [first.entry.id]
    assert sessions.session(context, pid).participant.lock_version == before
    with pytest.raises(InvalidInputError):
        refused_entries.record(context, pid, _refusal("k2", status=429))
    with pytest.raises(NotFoundError):
        refused_entries.open_entries(context, 999)


def test_the_same_entry_recorded_from_two_requests_at_once_is_kept_once(
    context: ServiceContext,
) -> None:
    pid = _participant(context)
    results = _race([lambda: refused_entries.record(context, pid, _refusal())] * 2)
    assert all(isinstance(r, refused_entries.Recorded) for r in results), results
    assert len({r.entry.id for r in results}) == 1
    assert len(refused_entries.open_entries(context, pid)) == 1


def test_a_re_entry_and_a_dismissal_at_once_close_the_refusal_once(
    context: ServiceContext,
) -> None:
    for _ in range(4):
        pid = _participant(context)
        entry = refused_entries.record(context, pid, _refusal()).entry
        results = _race(
            [
                partial(demonstrations.record, context, pid, Throw(0.7, 0.35), resolves=entry.id),
                partial(refused_entries.dismiss, context, pid, entry.id, "typed twice"),
            ]
        )
        failures = [r for r in results if isinstance(r, Exception)]
        assert len(failures) == 1 and isinstance(failures[0], StateConflictError), results
        stored = sessions.session(context, pid).view.demonstrations
        re_entered = isinstance(results[0], demonstrations.Recorded)
        assert len(stored) == (1 if re_entered else 0)
        assert refused_entries.open_entries(context, pid) == []


def test_a_refused_re_entry_leaves_the_refusal_open(context: ServiceContext) -> None:
    pid = _participant(context)
    entry = refused_entries.record(context, pid, _refusal()).entry
    with pytest.raises(InvalidInputError):
        demonstrations.record(context, pid, Throw(99.0), resolves=entry.id)
    assert [e.id for e in refused_entries.open_entries(context, pid)] == [entry.id]
    assert sessions.session(context, pid).view.demonstrations == ()
    with pytest.raises(InvalidInputError):
        refused_entries.dismiss(context, pid, entry.id, " ")
