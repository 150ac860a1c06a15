"""The real-world data-collection results (paper §IV-B, §V-B.1, figure 6a).

Distribution deviation e_dev (eq. 6) per participant and condition over the protocol's
intervals, mean and population SD per condition, a paired t-test natural vs active and
Cohen's d (mean difference over the root-mean-square of the two sample SDs; see
:mod:`demoshape.analysis.stats`). Also the questionnaire: per item, an independent-samples
t-test between the groups by the condition they met first.

The design and its trade-offs: ``docs/design/analysis-real_world.md``.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from typing import Any, TypeVar

import numpy as np
from numpy.typing import ArrayLike, NDArray

from demoshape.analysis.paper_data import Condition, PaperDataset
from demoshape.analysis.stats import Comparison, Summary, independent, paired, summarise
from demoshape.core import targets
from demoshape.core.binning import Binning, OutsideRule
from demoshape.core.grid import GridBinning
from demoshape.core.reward import deviation

# A condition key: a Condition or its name.
ConditionKey = TypeVar("ConditionKey", bound=str)

BALL_RADIUS = 0.025
PAPER_BINNING = Binning(0.3, 1.5, 0.2, OutsideRule.IGNORE, tolerance=BALL_RADIUS)


def uniform_target(binning: Binning, demonstrations: int) -> NDArray[np.int64]:
    """n_targ of the paper's uniform target: T demonstrations spread evenly (§IV-B.2)."""
    return targets.largest_remainder(targets.uniform(binning.n_bins), demonstrations)


def _counts(values: NDArray[np.float64], binning: Binning, lateral: Binning | None) -> Any:
    if lateral is None:
        return binning.counts(values)
    return GridBinning(binning, lateral).counts(values[:, 0], values[:, 1])


def _uncounted(values: NDArray[np.float64], binning: Binning, lateral: Binning | None) -> int:
    if lateral is None:
        return int((~binning.contains(values)).sum())
    inside = binning.contains(values[:, 0]) & lateral.contains(values[:, 1])
    return int((~inside).sum())


def _throws(values: ArrayLike, lateral: Binning | None) -> NDArray[np.float64]:
    """A block's throws: distances, or (distance, lateral offset) rows over two features."""
    array = np.asarray(values, dtype=np.float64)
    return np.atleast_1d(array) if lateral is None else array.reshape(-1, 2)


def participant_deviation(
    landing_distances: ArrayLike,
    binning: Binning = PAPER_BINNING,
    target: ArrayLike | None = None,
    lateral: Binning | None = None,
) -> float:
    """Eq. 6 for one participant's block; the target defaults to uniform over the block.

    With ``lateral`` the throws are (distance, lateral offset) pairs and eq. 6 is over the
    cells of the two binnings (``target`` then per cell, row-major; it must be given)."""
    values = _throws(landing_distances, lateral)
    if len(values) == 0:
        raise ValueError("a block needs at least one demonstration")
    if target is None and lateral is not None:
        raise ValueError("a block over two features needs its target over the cells")
    goal = uniform_target(binning, len(values)) if target is None else np.asarray(target)
    return float(deviation(_counts(values, binning, lateral), goal))


@dataclass(frozen=True)
class DeviationAnalysis:
    """e_dev per participant and condition, summaries and the paired natural-vs-active test.

    ``uncounted`` is the number of throws per condition that fell in no interval (outside the
    valid range by more than the tolerance); ``lateral`` is the second feature's binning of an
    analysis over two features.
    """

    binning: Binning
    deviations: dict[Condition, dict[int, float]]
    uncounted: dict[Condition, int]
    summaries: dict[Condition, Summary]
    paired_participants: tuple[int, ...]
    comparison: Comparison | None
    lateral: Binning | None = None

    def as_dict(self) -> dict[str, Any]:
        """JSON-ready fields (condition and participant keys as strings)."""
        extra = {} if self.lateral is None else {"lateral_binning": _binning_json(self.lateral)}
        return extra | {
            "binning": _binning_json(self.binning),
            "sd": "population (ddof=0)",
            "cohens_d": "mean difference / sqrt((s1^2 + s2^2) / 2), sample SDs",
            "deviations": {
                c.value: {str(k): v for k, v in sorted(d.items())}
                for c, d in self.deviations.items()
            },
            "uncounted": {c.value: n for c, n in self.uncounted.items()},
            "summaries": {c.value: s.as_dict() for c, s in self.summaries.items()},
            "paired_participants": list(self.paired_participants),
            "comparison": None if self.comparison is None else self.comparison.as_dict(),
        }


def _binning_json(b: Binning) -> dict[str, Any]:
    return {
        "low": b.low,
        "high": b.high,
        "interval": b.width,
        "tolerance": b.tolerance,
        "outside": b.outside.value,
        "edge": b.edge.value,
    }


def analyse_deviation(
    landing: Mapping[ConditionKey, Mapping[int, ArrayLike]],
    binning: Binning = PAPER_BINNING,
    target: ArrayLike | None = None,
    lateral: Binning | None = None,
) -> DeviationAnalysis:
    """§V-B.1: e_dev per participant and condition, and natural vs active (paired t-test).

    ``landing`` maps a condition to each participant's landing distances in one block (with
    ``lateral``: their (distance, lateral offset) pairs, e_dev over the cells). The paired
    test runs over the participants present under both conditions (natural minus active),
    when there are at least two of them.
    """
    deviations: dict[Condition, dict[int, float]] = {}
    uncounted: dict[Condition, int] = {}
    for condition, blocks in landing.items():
        key = Condition(condition)
        if not blocks:
            raise ValueError(f"no participants under {key.value}")
        deviations[key] = {
            k: participant_deviation(v, binning, target, lateral) for k, v in blocks.items()
        }
        uncounted[key] = sum(
            _uncounted(_throws(v, lateral), binning, lateral) for v in blocks.values()
        )
    summaries = {c: summarise(list(d.values())) for c, d in deviations.items()}
    both = tuple(
        sorted(
            set(deviations.get(Condition.NATURAL, {})) & set(deviations.get(Condition.ACTIVE, {}))
        )
    )
    comparison = None
    if len(both) >= 2:
        comparison = paired(
            [deviations[Condition.NATURAL][k] for k in both],
            [deviations[Condition.ACTIVE][k] for k in both],
        )
    return DeviationAnalysis(binning, deviations, uncounted, summaries, both, comparison, lateral)


def landing_by_condition(
    dataset: PaperDataset, *, pilot: bool = False
) -> dict[Condition, dict[int, NDArray[np.float64]]]:
    """The landing distances of a dataset read by :mod:`demoshape.analysis.paper_data`."""
    result: dict[Condition, dict[int, NDArray[np.float64]]] = {}
    for condition in Condition:
        chosen = dataset.condition(condition, pilot=pilot)
        if chosen:
            result[condition] = {p.participant: p.landing_distances for p in chosen}
    return result


@dataclass(frozen=True)
class QuestionnaireResponse:
    """One participant's Likert scores, with the condition they met first (§IV-B.5)."""

    participant: int | str
    first_condition: Condition | str
    answers: Mapping[str, float] = field(default_factory=dict)

    def __post_init__(self) -> None:
        object.__setattr__(self, "first_condition", Condition(self.first_condition))


@dataclass(frozen=True)
class ItemComparison:
    """One questionnaire item: scores by first condition, independent t-test natural - active."""

    item: str
    summaries: dict[Condition, Summary]
    comparison: Comparison | None

    def as_dict(self) -> dict[str, Any]:
        """JSON-ready fields."""
        return {
            "item": self.item,
            "summaries": {c.value: s.as_dict() for c, s in self.summaries.items()},
            "comparison": None if self.comparison is None else self.comparison.as_dict(),
        }


def analyse_questionnaire(responses: Iterable[QuestionnaireResponse]) -> list[ItemComparison]:
    """§V-B.1: per item, Student's t-test between the natural-first and active-first groups.

    The test and Cohen's d are natural minus active (the paper reports |d|). An item gets no
    test unless both groups have at least two scores.
    """
    scores: dict[str, dict[Condition, list[float]]] = {}
    for response in responses:
        condition = Condition(response.first_condition)
        for item, score in response.answers.items():
            scores.setdefault(item, {c: [] for c in Condition})[condition].append(float(score))
    result = []
    for item in sorted(scores):
        groups = scores[item]
        summaries = {c: summarise(v) for c, v in groups.items() if v}
        natural, active = groups[Condition.NATURAL], groups[Condition.ACTIVE]
        comparison = independent(natural, active) if min(len(natural), len(active)) >= 2 else None
        result.append(ItemComparison(item, summaries, comparison))
    return result
