from pathlib import Path

import numpy as np
import pytest

from demoshape.analysis.paper_data import (
    Condition,
    Demonstration,
    PaperDataError,
    PaperDataset,
    ParticipantData,
    read_paper_data,
    write_paper_data,
)
from support.shared_data import FORWARD, needs_shared


def participant(k: int, condition: Condition, n: int = 3, pilot: bool = False) -> ParticipantData:
    rng = np.random.default_rng(100 * k + len(condition.value) + pilot)
    demos = tuple(
        Demonstration(
            float(rng.uniform(0.3, 1.5)), rng.normal(size=(30, 6)), rng.normal(size=(30, 6))
        )
        for _ in range(n)
    )
    return ParticipantData(k, condition, demos, pilot)


@pytest.fixture
def root(tmp_path: Path) -> Path:
    dataset = PaperDataset(
        (
            participant(1, Condition.NATURAL),
            participant(2, Condition.NATURAL),
            participant(1, Condition.ACTIVE),
            participant(2, Condition.ACTIVE),
            participant(1, Condition.ACTIVE, pilot=True),
        )
    )
    write_paper_data(dataset, tmp_path / "forward")
    return tmp_path / "forward"


def test_round_trip_is_exact(root: Path) -> None:
    back = read_paper_data(root, include_pilot=True)
    for condition in Condition:
        for pilot in (False, True):
            for got in back.condition(condition, pilot=pilot):
                want = participant(got.participant, condition, pilot=pilot)
                assert len(got.demonstrations) == 3
                for g, w in zip(got.demonstrations, want.demonstrations, strict=True):
                    assert g.landing_distance == w.landing_distance
                    np.testing.assert_array_equal(g.joints, w.joints)
                    np.testing.assert_array_equal(g.hand, w.hand)
    assert [p.participant for p in back.condition("active", pilot=True)] == [1]


def test_pilots_are_skipped_unless_asked(root: Path) -> None:
    data = read_paper_data(root)
    assert all(not p.pilot for p in data.participants)
    assert len(data.participants) == 4


def test_writer_refuses_a_non_empty_directory(root: Path) -> None:
    with pytest.raises(FileExistsError):
        write_paper_data([participant(3, Condition.NATURAL)], root)
    assert len(read_paper_data(root).participants) == 4


def _edit(path: Path, line: int, text: str | None) -> None:
    lines = path.read_text().splitlines()
    if text is None:
        del lines[line - 1]
    else:
        lines[line - 1] = text
    path.write_text("\n".join(lines) + "\n")


@pytest.mark.parametrize(
    ("name", "line", "text", "line_in_message", "words"),
    [
        ("robot_trajs_sub_2.csv", 40, "1.0 2.0 3.0 4.0 5.0", 40, "expected 6 columns, got 5"),
        ("robot_hand_trajs_sub_2.csv", 7, "1.0 2.0 x 4.0 5.0 6.0", 7, "not a finite number: 'x'"),
        ("robot_trajs_sub_2.csv", 3, "1.0 2.0 nan 4.0 5.0 6.0", 3, "'nan'"),
        ("robot_trajs_sub_2.csv", 3, "1.0 2.0 inf 4.0 5.0 6.0", 3, "'inf'"),
        ("robot_trajs_sub_2.csv", 3, "1.0 2.0 1_0 4.0 5.0 6.0", 3, "'1_0'"),
        ("landing_dists_sub_2.csv", 2, "0.5 0.6", 2, "expected 1 columns, got 2"),
        ("landing_dists_sub_2.csv", 2, "", 2, "expected 1 columns, got 0"),
        ("robot_trajs_sub_2.csv", 1, "0 0 0 0 0 0", 1, "separator line"),
        # removing a row of the first demonstration: its 30th row is the next separator
        ("robot_trajs_sub_2.csv", 10, None, 31, "demonstration has 29 rows, expected 30"),
        # removing a row of the last demonstration: the file ends early
        ("robot_hand_trajs_sub_2.csv", 93, None, 63, "demonstration has 29 rows, expected 30"),
    ],
)
def test_malformed_files_name_file_and_line(
    root: Path, name: str, line: int, text: str | None, line_in_message: int, words: str
) -> None:
    path = root / "active" / name
    _edit(path, line, text)
    with pytest.raises(PaperDataError) as caught:
        read_paper_data(root)
    assert str(caught.value).startswith(f"{path}:{line_in_message}: ")
    assert words in str(caught.value)
    assert caught.value.path == path
    assert caught.value.line == line_in_message


def test_mismatched_number_of_demonstrations(root: Path) -> None:
    path = root / "natural" / "landing_dists_sub_1.csv"
    _edit(path, 3, None)
    with pytest.raises(PaperDataError, match=r"robot_trajs_sub_1\.csv: 3 demonstrations, but"):
        read_paper_data(root)


def test_missing_file(root: Path) -> None:
    (root / "natural" / "robot_hand_trajs_sub_2.csv").unlink()
    with pytest.raises(PaperDataError, match=r"robot_hand_trajs_sub_2\.csv: missing file"):
        read_paper_data(root)


def test_empty_file_and_missing_conditions(root: Path, tmp_path: Path) -> None:
    (root / "natural" / "landing_dists_sub_2.csv").write_text("\n\n")
    with pytest.raises(PaperDataError, match="empty file"):
        read_paper_data(root)
    (tmp_path / "nothing").mkdir()
    with pytest.raises(PaperDataError, match="neither"):
        read_paper_data(tmp_path / "nothing")
    with pytest.raises(PaperDataError, match="not a directory"):
        read_paper_data(tmp_path / "absent")


def test_malformed_pilot_is_ignored_unless_asked(root: Path) -> None:
    _edit(root / "active" / "pilot" / "robot_trajs_sub_1.csv", 5, "1 2 3")
    assert len(read_paper_data(root).participants) == 4
    with pytest.raises(PaperDataError, match=r"pilot/robot_trajs_sub_1\.csv:5: "):
        read_paper_data(root, include_pilot=True)


def test_demonstration_checks_its_shapes() -> None:
    with pytest.raises(ValueError, match="30 x 6"):
        Demonstration(1.0, np.zeros((29, 6)), np.zeros((30, 6)))
    with pytest.raises(ValueError, match="finite"):
        Demonstration(1.0, np.zeros((30, 6)), np.full((30, 6), np.nan))
    demo = Demonstration(1.0, np.zeros((30, 6)), np.zeros((30, 6)))
    with pytest.raises(ValueError, match="read-only"):
        demo.joints[0, 0] = 1.0


def test_duplicate_participants_are_rejected() -> None:
    with pytest.raises(ValueError, match="twice"):
        PaperDataset((participant(1, Condition.NATURAL), participant(1, Condition.NATURAL)))


@needs_shared
def test_reads_the_published_forward_data() -> None:
    data = read_paper_data(FORWARD)
    for condition in Condition:
        chosen = data.condition(condition)
        assert [p.participant for p in chosen] == list(range(1, 18))
        assert all(len(p.demonstrations) == 12 for p in chosen)
    first = data.condition("active")[0]
    assert first.demonstrations[0].landing_distance == pytest.approx(1.07)
    assert first.demonstrations[0].joints[0, 0] == pytest.approx(-0.954136133194)
    with_pilot = read_paper_data(FORWARD, include_pilot=True)
    pilots = [p.participant for p in with_pilot.condition("active", pilot=True)]
    assert pilots == [0, 1, 2, 101, 102]
