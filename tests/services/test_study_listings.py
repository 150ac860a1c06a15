"""The studies list and a study's participant list: a fixed number of statements, however many
studies and participants, and from a cold cache the same answer as from a warm one."""

from __future__ import annotations

from collections.abc import Callable

import pytest

from demoshape.services import (
    demonstrations,
    enrolment,
    planners,
    session_events,
    sessions,
    studies,
)
from demoshape.services.context import ServiceContext
from demoshape.services.enrolment import OrderOverride
from demoshape.study.errors import PlannerUnavailableError
from demoshape.study.protocol import paper_ballthrow
from demoshape.study.records import Throw
from support.statements import counted


def _populate(context: ServiceContext, participants_per_study: list[int]) -> list[int]:
    """Studies with that many participants each; each participant has thrown in
    familiarisation, and every study's second participant has withdrawn."""
    ids = []
    for count in participants_per_study:
        study = studies.create_study(context, paper_ballthrow())
        for ordinal in range(count):
            pid = enrolment.enrol(context, study.id).id
            demonstrations.record(context, pid, Throw(0.5 + 0.1 * ordinal))
            if ordinal == 1:
                session_events.withdraw(context, pid, "test")
        ids.append(study.id)
    return ids


def _statements(context: ServiceContext, listing: Callable[[], object]) -> int:
    with counted(context) as statements:
        listing()
    return len(statements)


def test_the_studies_list_runs_as_many_statements_for_one_study_as_for_many(
    context: ServiceContext, fresh: Callable[[], ServiceContext]
) -> None:
    _populate(context, [1])
    reader = fresh()
    one_cold = _statements(reader, lambda: studies.studies(reader))
    one_warm = _statements(reader, lambda: studies.studies(reader))
    _populate(context, [3, 4, 0])
    reader = fresh()
    many_cold = _statements(reader, lambda: studies.studies(reader))
    many_warm = _statements(reader, lambda: studies.studies(reader))
    assert (many_cold, many_warm) == (one_cold, one_warm)
    assert many_warm < many_cold


def test_a_participant_list_runs_as_many_statements_for_one_participant_as_for_many(
    context: ServiceContext, fresh: Callable[[], ServiceContext]
) -> None:
    small, large = _populate(context, [1, 6])
    reader = fresh()

    def listing(study_id: int) -> int:
        return _statements(reader, lambda: sessions.participants(reader, study_id))

    cold = [listing(small), listing(large)]
    warm = [listing(small), listing(large)]
    assert cold[0] == cold[1]
    assert warm[0] == warm[1] < cold[0]


def test_listings_from_a_cold_cache_give_what_the_writer_sees(
    context: ServiceContext, fresh: Callable[[], ServiceContext]
) -> None:
    ids = _populate(context, [3, 1, 0, 2])
    expected = {s.id: s.counts for s in studies.studies(context)}
    assert {s.id: s.counts for s in studies.studies(fresh())} == expected
    assert [expected[i].enrolled for i in ids] == [3, 1, 0, 2]
    assert [expected[i].withdrawn for i in ids] == [1, 0, 0, 1]
    for study_id in ids:
        seen = [(s.participant.id, s.view.state) for s in sessions.participants(context, study_id)]
        cold = [(s.participant.id, s.view.state) for s in sessions.participants(fresh(), study_id)]
        assert cold == seen
        assert [studies.study(fresh(), study_id).counts] == [expected[study_id]]


def test_the_studies_list_counts_sessions_whose_planner_file_is_missing(
    context: ServiceContext, fresh: Callable[[], ServiceContext]
) -> None:
    study = studies.create_study(context, paper_ballthrow())
    override = OrderOverride(("active", "natural"), ("forward", "backward"), "listing test")
    pid = enrolment.enrol(context, study.id, override).id
    session_events.end_familiarisation(context, pid, "straight to the active block")
    path = planners.planner_file(context.data_dir, study.protocol)
    assert path is not None
    path.unlink()
    reader = fresh()
    with pytest.raises(PlannerUnavailableError):
        sessions.participants(reader, study.id)
    assert studies.study(reader, study.id).counts.enrolled == 1
