"""Importing the paper's published data into a study (§IV-B): complete, exact, all or nothing."""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pytest
from sqlalchemy import func, select

from demoshape.analysis.paper_data import (
    Condition,
    Demonstration,
    PaperDataError,
    PaperDataset,
    ParticipantData,
    read_paper_data,
    write_paper_data,
)
from demoshape.services import exports as export
from demoshape.services.context import ServiceContext
from demoshape.services.paper_import import IMPORT_REASON, import_paper_data
from demoshape.store import repositories as repo
from demoshape.store.models import Demonstration as DemonstrationRow
from demoshape.store.models import Participant, SessionEvent, Study
from demoshape.study.errors import InvalidInputError, StateConflictError
from demoshape.study.session import State
from support.shared_data import PAPER_DATA, needs_shared


def synthetic(distances: dict[tuple[Condition, int], list[float]], pilot: int = 0) -> PaperDataset:
    """Participants with the given landing distances and smooth made-up trajectories."""
    ramp = np.linspace(0.0, 1.0, 30)[:, None]
    people = []
    for (condition, number), values in distances.items():
        demos = tuple(
            Demonstration(d, ramp * np.arange(1, 7) * d, ramp * np.arange(6) + d) for d in values
        )
        people.append(ParticipantData(number, condition, demos))
    for number in range(1, pilot + 1):
        demos = tuple(Demonstration(0.5, ramp * np.ones(6), ramp * np.ones(6)) for _ in range(12))
        people.append(ParticipantData(number, Condition.NATURAL, demos, pilot=True))
    return PaperDataset(tuple(people))


SPREAD = [0.31, 0.35, 0.55, 0.6, 0.75, 0.8, 0.95, 1.0, 1.15, 1.2, 1.35, 1.5]
HEAPED = [0.4] * 6 + [0.6] * 6


def written(tmp_path: Path, dataset: PaperDataset) -> Path:
    root = tmp_path / "paper" / "forward"
    write_paper_data(dataset, root)
    return tmp_path / "paper"


def counts(context: ServiceContext) -> tuple[int, int, int, int]:
    with context.database.reading() as session:
        return tuple(  # type: ignore[return-value]
            int(session.scalar(select(func.count()).select_from(model)) or 0)
            for model in (Study, Participant, DemonstrationRow, SessionEvent)
        )


def test_a_synthetic_folder_becomes_finished_sessions(
    context: ServiceContext, tmp_path: Path
) -> None:
    dataset = synthetic(
        {
            (Condition.NATURAL, 3): HEAPED,
            (Condition.ACTIVE, 3): SPREAD,
            (Condition.NATURAL, 8): SPREAD,
            (Condition.ACTIVE, 8): [0.28, *SPREAD[1:]],
        },
        pilot=2,
    )
    report = import_paper_data(context, written(tmp_path, dataset), study_name="synthetic")
    assert (report.participants, report.pilots, report.demonstrations) == (2, 0, 48)
    assert report.invalid == 0  # 0.28 m is within the ball's radius of the valid area
    records = export.read_study(context, report.study_id)
    assert [p.ordinal for p in records.participants] == [3, 8]
    assert [p.code for p in records.participants] == [
        f"paper-s{report.study_id}-sub-03",
        f"paper-s{report.study_id}-sub-08",
    ]
    assert all(p.override_reason == IMPORT_REASON for p in records.participants)
    assert set(records.states.values()) == {State.DONE}
    assert [t.id for t in records.protocol.tasks] == ["forward"]
    first = next(d for d in records.demonstrations[records.participants[1].id] if d.attempt == 1)
    assert (first.condition, first.landing_distance_m, first.interval) == ("natural", 0.31, 0)
    short = [
        d for d in records.demonstrations[records.participants[1].id] if d.condition == "active"
    ]
    assert (short[0].landing_distance_m, short[0].valid, short[0].interval) == (0.28, True, 0)
    assert short[2].counts_before == [2, 0, 0, 0, 0, 0]
    # The export in the paper's layout gives back exactly the files' numbers.
    out = tmp_path / "roundtrip"
    for name, content in export.paper_files(records).items():
        (out / name).parent.mkdir(parents=True, exist_ok=True)
        (out / name).write_bytes(content)
    again = read_paper_data(out / "forward")
    for original in dataset.condition(Condition.ACTIVE):
        copy = next(
            p for p in again.condition(Condition.ACTIVE) if p.participant == original.participant
        )
        for a, b in zip(original.demonstrations, copy.demonstrations, strict=True):
            assert a.landing_distance == b.landing_distance
            assert np.array_equal(a.joints, b.joints)
            assert np.array_equal(a.hand, b.hand)


def test_pilots_only_when_asked(context: ServiceContext, tmp_path: Path) -> None:
    dataset = synthetic({(Condition.NATURAL, 1): SPREAD, (Condition.ACTIVE, 1): SPREAD}, pilot=2)
    report = import_paper_data(
        context, written(tmp_path, dataset), study_name="with pilots", include_pilot=True
    )
    assert (report.participants, report.pilots, report.demonstrations) == (1, 2, 48)
    with context.database.reading() as session:
        codes = [p.code for p in repo.participants(session, report.study_id)]
    assert sorted(codes)[-1] == f"paper-s{report.study_id}-sub-01"
    assert sum("-pilot-" in c for c in codes) == 2


def test_a_second_import_of_the_same_name_is_refused(
    context: ServiceContext, tmp_path: Path
) -> None:
    root = written(tmp_path, synthetic({(Condition.NATURAL, 1): SPREAD}))
    import_paper_data(context, root, study_name="once")
    before = counts(context)
    with pytest.raises(StateConflictError, match="'once' already exists"):
        import_paper_data(context, root, study_name="once")
    assert counts(context) == before


def test_a_throw_the_protocol_refuses_rolls_everything_back(
    context: ServiceContext, tmp_path: Path
) -> None:
    # Participant 2's last throw (50 m) is beyond the protocol's plausible range; participant
    # 1 was already added to the transaction when it is found.
    dataset = synthetic(
        {(Condition.NATURAL, 1): SPREAD, (Condition.NATURAL, 2): [*SPREAD[:11], 50.0]}
    )
    with pytest.raises(InvalidInputError, match="natural sub_2 demonstration 12"):
        import_paper_data(context, written(tmp_path, dataset))
    assert counts(context) == (0, 0, 0, 0)


def test_an_unknown_task_is_refused(context: ServiceContext, tmp_path: Path) -> None:
    with pytest.raises(InvalidInputError, match="not 'sideways'"):
        import_paper_data(context, tmp_path, task="sideways")


@needs_shared
def test_the_published_forward_data(context: ServiceContext) -> None:
    report = import_paper_data(context, PAPER_DATA)
    assert (report.participants, report.demonstrations, report.invalid) == (17, 408, 0)
    records = export.read_study(context, report.study_id)
    seventh = next(p for p in records.participants if p.ordinal == 7)
    active = [d for d in records.demonstrations[seventh.id] if d.condition == "active"]
    assert min(d.landing_distance_m or 1.0 for d in active) == pytest.approx(0.28, abs=0.005)
    assert all(d.valid and d.joints is not None and len(d.joints) == 30 for d in active)
    data = read_paper_data(PAPER_DATA / "forward").condition(Condition.ACTIVE)[6]
    assert np.array_equal(np.array(active[4].hand_poses), data.demonstrations[4].hand)


@needs_shared
@pytest.mark.parametrize(
    ("file", "line", "new", "message"),
    [
        ("natural/robot_trajs_sub_5.csv", 40, "1 2 3", "expected 6 columns, got 3"),
        ("active/landing_dists_sub_12.csv", 3, "0.5x", "not a finite number"),
        ("active/robot_hand_trajs_sub_2.csv", 33, "inf inf inf inf inf inf", "rows"),
    ],
)
def test_malformed_copies_name_the_file_and_line_and_store_nothing(
    context: ServiceContext,
    tmp_path: Path,
    file: str,
    line: int,
    new: str,
    message: str,
) -> None:
    copy = tmp_path / "copy"
    shutil.copytree(PAPER_DATA / "forward", copy / "forward")
    target = copy / "forward" / file
    lines = target.read_text().splitlines()
    lines[line - 1] = new
    target.write_text("\n".join(lines) + "\n")
    with pytest.raises(PaperDataError) as caught:
        import_paper_data(context, copy)
    assert f"{target}:" in str(caught.value)
    assert message in str(caught.value)
    assert caught.value.line is not None
    assert counts(context) == (0, 0, 0, 0)
