"""analyze --edge-rule and --pilots on an SQLite file through the migrations (§V-B).

The paper's printed backward table is the ``truncate`` rule's; the default ``robust`` rule
gives slightly different numbers. Pilots are in a study only when imported with
``--include-pilot``.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from demoshape.analysis.paper_data import (
    Condition,
    Demonstration,
    ParticipantData,
    write_paper_data,
)
from support.cli_runner import run
from support.shared_data import PAPER_DATA, needs_shared

ON_EDGE = 0.3 + 0.2 * 2  # (ON_EDGE - 0.3) / 0.2 = 1.9999999999999998 in float64
# Against (2, ..., 2): robust counts (2, 2, 4, 4, 0, 0), e_dev 8 / 24; truncate puts the four
# edge throws in the second interval, (2, 6, 0, 4, 0, 0), e_dev 12 / 24.
EDGE_BLOCK = [0.35] * 2 + [0.55] * 2 + [ON_EDGE] * 4 + [1.0] * 4
SPREAD = [0.31, 0.35, 0.55, 0.6, 0.75, 0.8, 0.95, 1.0, 1.15, 1.2, 1.35, 1.5]  # e_dev 0
HEAPED = [0.35] * 12  # e_dev 20 / 24


@pytest.fixture(autouse=True)
def environment(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    monkeypatch.setenv("DATABASE_URL", f"sqlite:///{tmp_path / 'study.db'}")
    monkeypatch.setenv("DEMOSHAPE_DATA_DIR", str(tmp_path / "data"))
    return tmp_path


def analysed(study: str, *options: str) -> dict[str, Any]:
    code, out, err = run("analyze", "--study", study, "--json", *options)
    assert code == 0, err
    result: dict[str, Any] = json.loads(out)
    return result


def block(number: int, condition: Condition, values: list[float], pilot: bool = False) -> Any:
    ramp = np.linspace(0.0, 1.0, 30)[:, None] * np.ones(6)
    demos = tuple(Demonstration(v, ramp, ramp) for v in values)
    return ParticipantData(number, condition, demos, pilot)


def synthetic(root: Path) -> Path:
    """Participants 1 and 2; pilot 1 under both conditions, pilot 7 under active only."""
    natural, active = Condition.NATURAL, Condition.ACTIVE
    people = [
        block(1, natural, EDGE_BLOCK),
        block(1, active, SPREAD),
        block(2, natural, HEAPED),
        block(2, active, SPREAD),
        block(1, natural, [0.35] * 6 + [0.55] * 6, pilot=True),  # e_dev 16 / 24
        block(1, active, SPREAD, pilot=True),
        block(7, active, [1.4] * 12, pilot=True),  # e_dev 20 / 24
    ]
    write_paper_data(people, root / "forward")
    return root


def deviations(result: dict[str, Any]) -> dict[str, dict[str, float]]:
    found: dict[str, dict[str, float]] = result["tasks"]["forward"]["deviation"]["deviations"]
    return found


def test_the_edge_rule_decides_a_throw_on_an_interval_edge(tmp_path: Path) -> None:
    assert run("import-paper-data", str(synthetic(tmp_path / "paper")), "--study", "s")[0] == 0
    robust, truncate = analysed("s"), analysed("s", "--edge-rule", "truncate")
    assert deviations(robust)["natural"] == {"1": 8 / 24, "2": 20 / 24}
    assert deviations(truncate)["natural"] == {"1": 12 / 24, "2": 20 / 24}
    assert (robust["edge_rule"], truncate["edge_rule"]) == ("robust", "truncate")
    binning = truncate["tasks"]["forward"]["deviation"]["binning"]
    assert (binning["edge"], binning["tolerance"]) == ("truncate", 0.025)
    assert analysed("s", "--edge-rule", "robust") == robust
    code, out, _ = run("analyze", "--study", "s", "--edge-rule", "truncate")
    assert code == 0
    assert "edge rule truncate" in out.splitlines()[0]


def test_the_report_names_the_edge_rule(tmp_path: Path) -> None:
    assert run("import-paper-data", str(synthetic(tmp_path / "paper")), "--study", "s")[0] == 0
    folder = tmp_path / "report"
    code, _, err = run(
        "analyze", "--study", "s", "--edge-rule", "truncate", "--report", str(folder)
    )
    assert code == 0, err
    assert "edge rule truncate." in (folder / "forward" / "report.md").read_text()


def test_the_pilot_modes_pick_the_participants(tmp_path: Path) -> None:
    root = synthetic(tmp_path / "paper")
    code, out, err = run("import-paper-data", str(root), "--study", "p", "--include-pilot")
    assert code == 0, err
    assert "2 pilots" in out
    excluded = analysed("p")
    assert excluded["participants"].keys() == {"1", "2"}
    assert excluded["pilots"] == {"mode": "exclude", "in_study": 2, "analysed": 0}
    assert excluded["tasks"]["forward"]["excluded_blocks"] == 0
    assert analysed("p", "--pilots", "exclude") == excluded

    separate = analysed("p", "--pilots", "separate")
    assert separate["participants"].keys() == {"1001", "1002"}
    assert separate["pilots"] == {"mode": "separate", "in_study": 2, "analysed": 2}
    assert deviations(separate) == {
        "natural": {"1001": 16 / 24},
        "active": {"1001": 0.0, "1002": 20 / 24},
    }
    entry = separate["tasks"]["forward"]
    assert entry["deviation"]["paired_participants"] == [1001]
    assert entry["deviation"]["comparison"] is None
    assert (entry["blocks"], entry["excluded_blocks"]) == (3, 1)  # pilot 7 has no natural

    included = analysed("p", "--pilots", "include")
    assert included["pilots"] == {"mode": "include", "in_study": 2, "analysed": 2}
    summaries = included["tasks"]["forward"]["deviation"]["summaries"]
    assert (summaries["natural"]["n"], summaries["active"]["n"]) == (3, 4)
    assert included["tasks"]["forward"]["deviation"]["paired_participants"] == [1, 2, 1001]
    assert included["tasks"]["forward"]["deviation"]["comparison"]["df"] == 2
    code, out, _ = run("analyze", "--study", "p", "--pilots", "include")
    assert "pilots: 2 in the study, pooled with the main participants" in out


def test_a_study_imported_without_pilots_says_it_has_none(tmp_path: Path) -> None:
    assert run("import-paper-data", str(synthetic(tmp_path / "paper")), "--study", "s")[0] == 0
    separate = analysed("s", "--pilots", "separate")
    assert separate["participants"] == {}
    assert separate["pilots"]["in_study"] == separate["pilots"]["analysed"] == 0
    assert "--include-pilot" in separate["pilots"]["note"]
    assert separate["tasks"]["forward"]["deviation"] is None
    included = analysed("s", "--pilots", "include")
    assert "--include-pilot" in included["pilots"]["note"]
    assert included["tasks"] == analysed("s")["tasks"]
    assert "note" not in analysed("s")["pilots"]
    code, out, _ = run("analyze", "--study", "s", "--pilots", "separate")
    assert code == 0
    assert "the study has no pilots" in out
    assert "forward: no complete block" in out


def test_bad_choices_exit_2_with_one_line(tmp_path: Path) -> None:
    assert run("import-paper-data", str(synthetic(tmp_path / "paper")), "--study", "s")[0] == 0
    for option, value, message in (
        ("--edge-rule", "round", "--edge-rule must be one of robust, truncate, not 'round'"),
        ("--pilots", "all", "--pilots must be one of exclude, separate, include, not 'all'"),
    ):
        code, out, err = run("analyze", "--study", "s", option, value)
        assert code == 2
        assert err.strip() == f"error: {message}"
        assert out == ""


def summary_numbers(result: dict[str, Any], task: str) -> tuple[float, ...]:
    """M and SD per condition, t, df and d, rounded as the paper prints them."""
    deviation = result["tasks"][task]["deviation"]
    natural, active = deviation["summaries"]["natural"], deviation["summaries"]["active"]
    test = deviation["comparison"]
    return (
        round(natural["mean"], 3),
        round(natural["sd"], 3),
        round(active["mean"], 3),
        round(active["sd"], 3),
        round(test["t"], 2),
        test["df"],
        round(test["cohens_d"], 2),
    )


@needs_shared
def test_truncate_gives_the_papers_printed_backward_table() -> None:
    code, _, err = run("import-paper-data", str(PAPER_DATA), "--task", "backward", "--study", "b")
    assert code == 0, err
    printed = (0.466, 0.115, 0.216, 0.131, 5.46, 16, 1.97)
    assert summary_numbers(analysed("b", "--edge-rule", "truncate"), "backward") == printed
    robust = (0.471, 0.118, 0.221, 0.128, 5.83, 16, 1.98)
    assert summary_numbers(analysed("b"), "backward") == robust
    assert summary_numbers(analysed("b", "--edge-rule", "robust"), "backward") == robust

    code, _, err = run("import-paper-data", str(PAPER_DATA), "--study", "f")
    assert code == 0, err
    printed = (0.520, 0.116, 0.186, 0.120, 10.43, 16, 2.74)
    assert summary_numbers(analysed("f"), "forward") == printed
    assert summary_numbers(analysed("f", "--edge-rule", "truncate"), "forward") == printed


@needs_shared
def test_the_published_backward_pilots() -> None:
    args = ("import-paper-data", str(PAPER_DATA), "--task", "backward", "--include-pilot")
    code, out, err = run(*args, "--study", "b", "--json")
    assert code == 0, err
    assert (json.loads(out)["participants"], json.loads(out)["pilots"]) == (17, 5)
    excluded = analysed("b", "--edge-rule", "truncate")
    assert summary_numbers(excluded, "backward") == (0.466, 0.115, 0.216, 0.131, 5.46, 16, 1.97)
    assert excluded["pilots"] == {"mode": "exclude", "in_study": 5, "analysed": 0}
    separate = analysed("b", "--pilots", "separate")
    deviation = separate["tasks"]["backward"]["deviation"]
    # Pilots 0, 1, 2 gave both blocks, 101 and 102 only the active one.
    assert deviation["paired_participants"] == [1001, 1002, 1003]
    assert summary_numbers(separate, "backward") == (0.556, 0.079, 0.1, 0.097, 17.0, 2, 3.85)
    included = analysed("b", "--pilots", "include")
    assert len(included["tasks"]["backward"]["deviation"]["paired_participants"]) == 20
    assert summary_numbers(included, "backward") == (0.483, 0.117, 0.193, 0.131, 6.96, 19, 2.19)
