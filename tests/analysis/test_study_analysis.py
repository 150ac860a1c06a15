"""The analysis of a stored study (§V-B) against values computed by hand."""

from __future__ import annotations

import json
import math
import warnings
from collections.abc import Iterator
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from scipy import stats

from demoshape.analysis.paper_data import Condition
from demoshape.analysis.study_analysis import (
    AnswerRecord,
    BlockRecord,
    StudyData,
    analyse_study,
    bc_summary,
)
from demoshape.core.binning import Binning, EdgeRule
from demoshape.services import demonstrations, enrolment, questionnaire, session_events, studies
from demoshape.services.analysis_records import read_study_data
from demoshape.services.context import ServiceContext
from demoshape.services.enrolment import OrderOverride
from demoshape.store.database import Database
from demoshape.store.migrate import upgrade
from demoshape.study.protocol import Protocol, paper_ballthrow
from demoshape.study.records import Throw

# Two intervals [0, 0.5), [0.5, 1.0]; four demonstrations per block, target (2, 2).
LOW, HIGH = 0.2, 0.7
# e_dev = sum |n_targ - n| / (2T): (4, 0) -> 0.5, (3, 1) -> 0.25, (2, 2) -> 0.
BLOCKS = {
    1: ([LOW] * 4, [LOW, LOW, HIGH, HIGH]),
    2: ([LOW] * 3 + [HIGH], [HIGH, LOW, HIGH, LOW]),
    3: ([HIGH] * 4, [LOW] * 3 + [HIGH]),
    4: ([LOW, HIGH, HIGH, HIGH], [LOW, HIGH, LOW, HIGH]),
}
NATURAL = [0.5, 0.25, 0.5, 0.25]
ACTIVE = [0.0, 0.0, 0.25, 0.0]
# Natural - active: 0.5, 0.25, 0.25, 0.25: mean 0.3125, sample SD 0.125, so t = 5 with df 3.
# Cohen's d: 0.3125 / sqrt((var_n + var_a) / 2), sample variances 0.0625/3 and 0.046875/3.
COHENS_D = 0.3125 / math.sqrt((0.0625 / 3 + 0.046875 / 3) / 2)


def data(**changes: Any) -> StudyData:
    blocks = tuple(
        BlockRecord(k, "forward", condition, tuple(values))
        for k, (natural, active) in BLOCKS.items()
        for condition, values in (("natural", natural), ("active", active))
    )
    base = StudyData(
        study_id=1,
        name="hand",
        protocol_checksum="0" * 64,
        tasks=("forward",),
        binning=Binning(0.0, 1.0, 0.5),
        target=(2, 2),
        participants={k: f"P-{k}" for k in BLOCKS},
        blocks=blocks,
        answers=(
            AnswerRecord(1, "natural", {"q": 5}),
            AnswerRecord(3, "natural", {"q": 4}),
            AnswerRecord(2, "active", {"q": 2}),
            AnswerRecord(4, "active", {"q": 3}),
        ),
    )
    return replace(base, **changes)


def check_hand_values(result: dict[str, Any]) -> None:
    task = result["tasks"]["forward"]
    deviation = task["deviation"]
    assert list(deviation["deviations"]["natural"].values()) == NATURAL
    assert list(deviation["deviations"]["active"].values()) == ACTIVE
    natural, active = deviation["summaries"]["natural"], deviation["summaries"]["active"]
    assert natural["mean"] == pytest.approx(0.375)
    assert natural["sd"] == pytest.approx(0.125)  # population SD
    assert active["mean"] == pytest.approx(0.0625)
    assert active["sd"] == pytest.approx(math.sqrt(0.25**2 / 4 - 0.0625**2))
    test = deviation["comparison"]
    assert test["t"] == pytest.approx(5.0)
    assert test["df"] == 3
    assert test["p"] == pytest.approx(2 * stats.t.sf(5.0, 3))
    assert test["cohens_d"] == pytest.approx(COHENS_D)


def check_questionnaire(result: dict[str, Any]) -> None:
    # Natural first 5, 4 (M 4.5); active first 2, 3 (M 2.5); pooled variance 0.5, so
    # t = 2 / sqrt(0.5 * (1/2 + 1/2)) with df 2, d = 2 / sqrt(0.5).
    (item,) = result["questionnaire"]
    assert item["item"] == "q"
    assert item["summaries"]["natural"]["mean"] == pytest.approx(4.5)
    assert item["summaries"]["active"]["mean"] == pytest.approx(2.5)
    assert item["comparison"]["t"] == pytest.approx(2 / math.sqrt(0.5))
    assert item["comparison"]["df"] == 2
    assert item["comparison"]["cohens_d"] == pytest.approx(2 / math.sqrt(0.5))


def test_hand_computed_deviation_and_questionnaire() -> None:
    result = analyse_study(data()).as_dict()
    check_hand_values(result)
    check_questionnaire(result)
    assert result["bc"] is None
    assert result["participants"] == {"1": "P-1", "2": "P-2", "3": "P-3", "4": "P-4"}


def test_a_task_without_complete_blocks_has_no_test() -> None:
    result = analyse_study(data(tasks=("forward", "backward"))).as_dict()
    assert result["tasks"]["backward"] == {
        "task": "backward",
        "blocks": 0,
        "excluded_blocks": 0,
        "deviation": None,
    }


def test_values_within_the_tolerance_count_at_the_edge() -> None:
    shifted = tuple(
        BlockRecord(b.participant, b.task, b.condition, (-0.02, *b.landing_distances[1:]))
        if (b.participant, b.condition) == (1, "natural")
        else b
        for b in data().blocks
    )
    counted = analyse_study(data(blocks=shifted, binning=Binning(0, 1, 0.5, tolerance=0.025)))
    ignored = analyse_study(data(blocks=shifted))
    counted_dev = counted.tasks[0].deviation
    ignored_dev = ignored.tasks[0].deviation
    assert counted_dev is not None and ignored_dev is not None
    assert counted_dev.deviations[Condition.NATURAL][1] == 0.5
    assert ignored_dev.uncounted[Condition.NATURAL] == 1
    assert ignored_dev.deviations[Condition.NATURAL][1] == 0.375  # (3, 0) against (2, 2)


def test_the_edge_rule_reaches_the_intervals() -> None:
    """[0.5, 0.7), [0.7, 0.9]: (0.7 - 0.5) / 0.2 is 0.9999999999999998 in float64."""
    edge = 0.5 + 0.2
    blocks = (
        BlockRecord(1, "forward", "natural", (0.48, 0.55, edge, edge)),
        BlockRecord(1, "forward", "active", (0.55, 0.6, 0.8, 0.92)),
    )
    study = data(blocks=blocks, binning=Binning(0.5, 0.9, 0.2, tolerance=0.025))
    robust = analyse_study(study)
    truncate = analyse_study(study, edge_rule=EdgeRule.TRUNCATE)
    assert robust.data.binning.edge is EdgeRule.ROBUST
    assert truncate.data.binning.edge is EdgeRule.TRUNCATE
    as_robust, as_truncate = robust.as_dict(), truncate.as_dict()
    assert (as_robust["edge_rule"], as_truncate["edge_rule"]) == ("robust", "truncate")
    # Robust (2, 2): 0; truncate (4, 0): 0.5. The tolerance's 0.48 and 0.92 count under both.
    assert deviations_of(as_robust) == {"natural": {"1": 0.0}, "active": {"1": 0.0}}
    assert deviations_of(as_truncate) == {"natural": {"1": 0.5}, "active": {"1": 0.0}}


def deviations_of(result: dict[str, Any]) -> dict[str, dict[str, float]]:
    found: dict[str, dict[str, float]] = result["tasks"]["forward"]["deviation"]["deviations"]
    return found


def test_bc_summary_pairs_natural_and_active_over_the_targets() -> None:
    summary = bc_summary({"overall": {"natural": [0.3, 0.5, 0.4], "active": [0.1, 0.2, 0.3]}})
    entry = summary["overall"]
    assert entry["summaries"]["natural"]["mean"] == pytest.approx(0.4)
    # Differences 0.2, 0.3, 0.1: mean 0.2, sample SD 0.1, t = 0.2 / (0.1 / sqrt 3).
    assert entry["comparison"]["t"] == pytest.approx(0.2 / (0.1 / math.sqrt(3)))
    assert entry["comparison"]["df"] == 2
    assert bc_summary({"unseen": {"active": [0.1, 0.2]}})["unseen"]["comparison"] is None


def small_protocol() -> Protocol:
    body = paper_ballthrow().model_dump(mode="json") | {
        "name": "hand-computed",
        "tasks": [{"id": "forward", "label": "Forward", "direction": 1}],
        "demonstrations_per_block": 4,
        "feature": {"low": 0.0, "high": 1.0, "interval": 0.5, "plausible_max": 10.0},
        "questionnaire": {"items": [{"id": "q", "text": "How important?"}], "after_condition": 1},
    }
    return Protocol.model_validate(body)


@pytest.fixture
def context(tmp_path: Path) -> Iterator[ServiceContext]:
    url = f"sqlite:///{tmp_path / 'demoshape.db'}"
    upgrade(url)
    database = Database(url)
    yield ServiceContext(database, tmp_path / "data")
    database.dispose()


def test_a_study_run_through_the_service(context: ServiceContext) -> None:
    """Four participants (one correction, one invalid throw), one who withdraws."""
    study_id = studies.create_study(context, small_protocol()).id
    answers = {1: 5, 2: 2, 3: 4, 4: 3}
    for k, (natural, active) in BLOCKS.items():
        order = ("natural", "active") if k % 2 else ("active", "natural")
        override = OrderOverride(order, ("forward",), "hand-computed test")
        participant = enrolment.enrol(context, study_id, override)
        session_events.end_familiarisation(context, participant.id, "test")
        blocks = {"natural": natural, "active": active}
        for position, condition in enumerate(order):
            for i, distance in enumerate(blocks[condition]):
                if k == 1 and i == 0:
                    wrong = demonstrations.record(context, participant.id, Throw(1.0 - distance))
                    demonstrations.correct(
                        context, participant.id, wrong.demonstration.id, "typo", None
                    )
                if k == 2 and i == 1:
                    demonstrations.record(context, participant.id, Throw(None))  # missed the area
                demonstrations.record(context, participant.id, Throw(distance))
            if position == 0:
                questionnaire.submit_questionnaire(
                    context, participant.questionnaire_token, {"q": answers[k]}
                )
    leaver = enrolment.enrol(
        context, study_id, OrderOverride(("natural", "active"), ("forward",), "x")
    )
    session_events.end_familiarisation(context, leaver.id, "test")
    for _ in range(4):
        demonstrations.record(context, leaver.id, Throw(LOW))
    session_events.withdraw(context, leaver.id, "left")

    study = read_study_data(context, study_id)
    assert study.excluded_blocks == {"forward": 2}
    result = analyse_study(study).as_dict()
    check_hand_values(result)
    check_questionnaire(result)
    assert result["tasks"]["forward"]["blocks"] == 8


def test_a_degenerate_test_gives_null_not_infinity() -> None:
    """Every paired difference 0.25: the t statistic is infinite, which JSON cannot hold."""
    blocks = (
        BlockRecord(1, "forward", "natural", (LOW, LOW, LOW, HIGH)),
        BlockRecord(1, "forward", "active", (LOW, LOW, HIGH, HIGH)),
        BlockRecord(2, "forward", "natural", (HIGH, HIGH, HIGH, HIGH)),
        BlockRecord(2, "forward", "active", (LOW, HIGH, HIGH, HIGH)),
    )
    with np.errstate(all="ignore"), warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        result = analyse_study(data(blocks=blocks, answers=())).as_dict()
    test = result["tasks"]["forward"]["deviation"]["comparison"]
    assert test["t"] is None
    assert test["df"] == 1
    json.dumps(result, allow_nan=False)
