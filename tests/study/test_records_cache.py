"""Writes through the records cache: what a service answers from it is what the database holds.

Every session write appends to the cached records and caches the session derived from them;
another service over the same database (another process) sees nothing of that cache, so it
must derive exactly the same session from the rows.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from pathlib import Path

import pytest

from demoshape.store.database import Database
from demoshape.study.protocol import paper_ballthrow
from demoshape.study.records import Throw
from demoshape.study.service import OrderOverride, StudyService
from demoshape.study.snapshot import SessionSnapshot
from study.conftest import Clock


def _participant(service: StudyService) -> int:
    study = service.create_study(paper_ballthrow()).study
    override = OrderOverride(("active", "natural"), ("forward", "backward"), "cache test")
    return service.enrol(study.id, override).id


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


@pytest.fixture
def fresh(tmp_path: Path, database_url: str, clock: Clock) -> Iterator[Callable[[], StudyService]]:
    """A new service on the same database each call: an empty cache, as in another process."""
    databases: list[Database] = []

    def make() -> StudyService:
        databases.append(Database(database_url))
        return StudyService(databases[-1], tmp_path / "data", clock)

    yield make
    for database in databases:
        database.dispose()


def test_every_kind_of_write_leaves_the_session_the_database_gives(
    service: StudyService, fresh: Callable[[], StudyService]
) -> None:
    pid = _participant(service)
    steps: list[Callable[[], object]] = [
        lambda: service.record(pid, Throw(1.0)),
        lambda: service.record(pid, Throw(2.0)),  # outside the valid area
        lambda: service.pause(pid, "a break"),
        lambda: service.resume(pid, None),
        lambda: service.end_familiarisation(pid, "enough practice"),
    ]
    steps += [lambda d=d: service.record(pid, Throw(d)) for d in (0.4, 0.7, 1.4, 0.9)]
    for step in steps:
        step()
        assert _summary(service.session(pid)) == _summary(fresh().session(pid))
    last = service.session(pid).view.demonstrations[-1]
    service.correct(pid, last.id, "misread the tape", Throw(1.1))
    assert _summary(service.session(pid)) == _summary(fresh().session(pid))


def test_a_write_by_another_process_is_seen_and_builds_on(
    service: StudyService, fresh: Callable[[], StudyService]
) -> None:
    pid = _participant(service)
    service.end_familiarisation(pid, None)
    service.record(pid, Throw(0.5))
    other = fresh()
    other.record(pid, Throw(0.7))
    other.pause(pid, None)
    # This service's cache is one version behind: it must read the rows, not answer from it.
    assert service.session(pid).view.state.value == "paused"
    other.resume(pid, None)
    recorded = service.record(pid, Throw(0.9))
    assert recorded.demonstration.attempt == 3
    assert _summary(recorded.snapshot) == _summary(fresh().session(pid))


def test_cached_sessions_are_never_changed_by_later_writes(service: StudyService) -> None:
    pid = _participant(service)
    service.end_familiarisation(pid, None)
    before = service.session(pid)
    version, throws = before.participant.lock_version, len(before.view.demonstrations)
    service.record(pid, Throw(0.5))
    service.pause(pid, None)
    assert before.participant.lock_version == version
    assert len(before.view.demonstrations) == throws
    assert service.session(pid).participant.lock_version == version + 2
