import json
import math
from pathlib import Path

import numpy as np
import pytest

from demoshape.analysis.paper_data import Condition, read_paper_data
from demoshape.analysis.real_world import (
    PAPER_BINNING,
    QuestionnaireResponse,
    analyse_deviation,
    analyse_questionnaire,
    landing_by_condition,
    participant_deviation,
    uniform_target,
)
from demoshape.analysis.report import write_report
from demoshape.core.binning import Binning, OutsideRule
from support.shared_data import FORWARD, needs_shared

# Two throws in each of the paper's six intervals: e_dev = 0.
BALANCED = [0.3, 0.45, 0.5, 0.65, 0.7, 0.85, 0.9, 1.05, 1.1, 1.25, 1.3, 1.5]


def test_uniform_target_of_the_paper() -> None:
    assert uniform_target(PAPER_BINNING, 12).tolist() == [2] * 6
    assert uniform_target(PAPER_BINNING, 13).tolist() == [3, 2, 2, 2, 2, 2]


def test_deviation_of_a_block() -> None:
    assert participant_deviation(BALANCED) == 0.0
    # all twelve in one interval: |2 - 12| + 5 * 2 = 20, over 2 T = 24
    assert participant_deviation([0.95] * 12) == pytest.approx(20 / 24)
    # the top edge counts in the last interval, the left edge of an interval in that interval
    assert (
        participant_deviation([0.3, 0.45, 0.5, 0.5, 0.7, 0.85, 0.9, 1.05, 1.1, 1.25, 1.5, 1.5])
        == 0.0
    )


def test_ball_radius_tolerance_at_the_edges() -> None:
    near = [0.28, *BALANCED[1:]]
    assert participant_deviation(near) == 0.0
    # further out than the ball radius: in no interval, so the first interval misses one
    assert participant_deviation([0.27, *BALANCED[1:]]) == pytest.approx(1 / 24)
    strict = Binning(0.3, 1.5, 0.2, OutsideRule.IGNORE)
    assert participant_deviation(near, strict) == pytest.approx(1 / 24)
    assert participant_deviation([1.52, *BALANCED[:-1]]) == 0.0


def test_explicit_target() -> None:
    assert participant_deviation([0.35] * 4, target=[4, 0, 0, 0, 0, 0]) == 0.0


def test_analysis_pairs_participants_present_in_both_conditions() -> None:
    rng = np.random.default_rng(3)
    natural = {k: rng.uniform(0.3, 0.5 + 0.2 * k, 12) for k in range(1, 6)}
    active = {k: rng.permutation(BALANCED) for k in range(2, 7)}
    active[6] = np.append(active[6][:-1], 3.0)
    result = analyse_deviation({"natural": natural, "active": active})
    assert result.paired_participants == (2, 3, 4, 5)
    assert result.summaries[Condition.ACTIVE].n == 5
    assert result.uncounted == {Condition.NATURAL: 0, Condition.ACTIVE: 1}
    assert result.deviations[Condition.ACTIVE][6] == pytest.approx(1 / 24)
    assert result.comparison is not None
    assert result.comparison.df == 3
    assert result.comparison.t > 0
    encoded = json.loads(json.dumps(result.as_dict()))
    assert encoded["deviations"]["active"]["2"] == 0.0
    assert encoded["binning"]["tolerance"] == 0.025


def test_one_condition_gives_no_test() -> None:
    result = analyse_deviation({"active": {1: BALANCED, 2: BALANCED}})
    assert result.comparison is None
    assert result.as_dict()["comparison"] is None
    with pytest.raises(ValueError, match="no participants"):
        analyse_deviation({"natural": {}})


def test_questionnaire_reproduces_the_papers_test() -> None:
    # scores with the paper's means and SDs (§V-B.1):
    # natural first 2.875 (1.269), active first 4.125 (0.781)
    natural = [1, 1, 2, 3, 4, 4, 4, 4]
    active = [3, 3, 4, 4, 4, 5, 5, 5]
    responses = [
        QuestionnaireResponse(i, "natural", {"diversity": s, "velocity": 3})
        for i, s in enumerate(natural)
    ] + [QuestionnaireResponse(10 + i, "active", {"diversity": s}) for i, s in enumerate(active)]
    items = {item.item: item for item in analyse_questionnaire(responses)}
    diversity = items["diversity"]
    assert diversity.summaries[Condition.NATURAL].mean == pytest.approx(2.875)
    assert diversity.summaries[Condition.NATURAL].sd == pytest.approx(1.269, abs=5e-4)
    assert diversity.summaries[Condition.ACTIVE].sd == pytest.approx(0.781, abs=5e-4)
    assert diversity.comparison is not None
    assert diversity.comparison.df == 14
    assert diversity.comparison.t == pytest.approx(-2.220, abs=5e-4)
    assert diversity.comparison.p < 0.05
    assert diversity.comparison.cohens_d == pytest.approx(-1.11, abs=5e-3)
    assert items["velocity"].comparison is None
    assert json.loads(json.dumps(items["velocity"].as_dict()))["summaries"]["natural"]["n"] == 8


def test_report_writes_markdown_and_figures(tmp_path: Path) -> None:
    rng = np.random.default_rng(5)
    landing = {
        "natural": {k: rng.uniform(0.3, 0.7 + 0.2 * k, 12) for k in range(4)},
        "active": {k: rng.permutation(BALANCED) for k in range(4)},
    }
    items = analyse_questionnaire(
        [
            QuestionnaireResponse(k, c, {"diversity": (k % 5) + 1})
            for k in range(8)
            for c in ["natural" if k < 4 else "active"]
        ]
    )
    errors = {"unseen": {"natural": rng.uniform(0, 0.5, 19), "active": rng.uniform(0, 0.3, 19)}}
    path = write_report(tmp_path / "r", landing, questionnaire=items, landing_errors=errors)
    text = path.read_text()
    assert "paired t(3) = " in text
    assert "| active | 4 | 0.000 | 0.000 | 0 |" in text
    assert "independent t(6)" in text
    assert "| unseen | natural | 19 |" in text
    for name in ("deviation", "landing_natural", "landing_active", "landing_error"):
        assert f"({name}.png)" in text
        assert (tmp_path / "r" / f"{name}.png").read_bytes()[:4] == b"\x89PNG"


@needs_shared
def test_reproduces_the_papers_forward_deviation() -> None:
    """§V-B.1, forward: natural 0.520 (0.116), active 0.186 (0.120), t(16) = 10.43, d = 2.74."""
    result = analyse_deviation(landing_by_condition(read_paper_data(FORWARD)))
    natural, active = result.summaries[Condition.NATURAL], result.summaries[Condition.ACTIVE]
    assert (round(natural.mean, 3), round(natural.sd, 3)) == (0.520, 0.116)
    assert (round(active.mean, 3), round(active.sd, 3)) == (0.186, 0.120)
    assert result.comparison is not None
    assert result.comparison.df == 16
    assert round(result.comparison.t, 2) == 10.43
    assert result.comparison.p < 0.001
    assert round(result.comparison.cohens_d, 2) == 2.74
    assert result.paired_participants == tuple(range(1, 18))
    assert result.uncounted == {Condition.NATURAL: 0, Condition.ACTIVE: 0}
    assert not math.isnan(result.comparison.p)


@needs_shared
def test_the_out_of_range_active_throw_decides_the_reproduction() -> None:
    landing = landing_by_condition(read_paper_data(FORWARD))
    assert float(np.min(landing[Condition.ACTIVE][7])) == pytest.approx(0.28)
    strict = analyse_deviation(landing, Binning(0.3, 1.5, 0.2, OutsideRule.IGNORE))
    assert round(strict.summaries[Condition.ACTIVE].mean, 3) == 0.184
    assert strict.uncounted[Condition.ACTIVE] == 1
