"""The analysis of a stored study (paper §V-B, figure 6), over plain records.

The study layer (:mod:`demoshape.services.analysis_records`) gathers a :class:`StudyData`: per
task the complete blocks of the participants who did not withdraw, each block's valid,
non-voided landing distances in order (over two features with their lateral offsets, e_dev
then over the cells), the protocol's intervals and target, and the
questionnaire answers with the condition each participant met first. This module imports
neither the web nor the store.

The design and its trade-offs: ``docs/design/analysis-study_analysis.md``.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, replace
from enum import StrEnum
from typing import Any

from demoshape.analysis.real_world import (
    DeviationAnalysis,
    ItemComparison,
    QuestionnaireResponse,
    analyse_deviation,
    analyse_questionnaire,
)
from demoshape.analysis.stats import paired, summarise
from demoshape.core.binning import Binning, EdgeRule, OutsideRule

LandingErrors = Mapping[str, Mapping[str, Sequence[float]]]
"""Per BC test set, each condition's landing errors e_dist (m), one per target."""


NO_PILOTS = "the study has no pilots (import-paper-data stores them only with --include-pilot)"


class PilotMode(StrEnum):
    """Which participants the analysis takes: the main ones (``exclude``, as the paper did),
    the pilots on their own (``separate``) or both pooled (``include``)."""

    EXCLUDE = "exclude"
    SEPARATE = "separate"
    INCLUDE = "include"

    def takes(self, pilot: bool) -> bool:
        """Whether a participant (a pilot or not) is analysed in this mode."""
        if self is PilotMode.INCLUDE:
            return True
        return pilot == (self is PilotMode.SEPARATE)


@dataclass(frozen=True)
class BlockRecord:
    """A participant's complete block: the valid, non-voided landing distances in order
    (over two features also their lateral offsets, in the same order)."""

    participant: int
    task: str
    condition: str
    landing_distances: tuple[float, ...]
    lateral_offsets: tuple[float, ...] | None = None

    def throws(self) -> list[float] | list[list[float]]:
        """The distances, or over two features the (distance, lateral offset) pairs."""
        if self.lateral_offsets is None:
            return list(self.landing_distances)
        pairs = zip(self.landing_distances, self.lateral_offsets, strict=True)
        return [[d, lateral] for d, lateral in pairs]


@dataclass(frozen=True)
class AnswerRecord:
    """A participant's questionnaire answers and the condition they met first."""

    participant: int
    first_condition: str
    answers: Mapping[str, float]


@dataclass(frozen=True)
class StudyData:
    """What the analysis of one study needs (see the module docstring).

    ``participants`` maps the analysed participants' enrolment numbers to pseudonymous codes;
    ``excluded_blocks`` counts their blocks left out per task (incomplete, or of a participant
    who withdrew), and ``excluded_answers`` the questionnaire answers left out of ``answers``
    by the experimenter. ``pilots`` holds the enrolment numbers of every pilot in the study,
    analysed or not, and ``pilot_mode`` how the participants were picked. ``lateral`` is the
    second feature's binning of a study over two features (``target`` is then per cell).
    """

    study_id: int
    name: str
    protocol_checksum: str
    tasks: tuple[str, ...]
    binning: Binning
    target: tuple[int, ...]
    participants: Mapping[int, str]
    blocks: tuple[BlockRecord, ...]
    answers: tuple[AnswerRecord, ...] = ()
    excluded_blocks: Mapping[str, int] = field(default_factory=dict)
    excluded_answers: int = 0
    pilots: frozenset[int] = frozenset()
    pilot_mode: PilotMode = PilotMode.EXCLUDE
    lateral: Binning | None = None

    def pilots_summary(self) -> dict[str, Any]:
        """The pilot mode, how many pilots the study has and analyses, and why none, if so."""
        result: dict[str, Any] = {
            "mode": self.pilot_mode.value,
            "in_study": len(self.pilots),
            "analysed": len(self.pilots & set(self.participants)),
        }
        if not self.pilots and self.pilot_mode is not PilotMode.EXCLUDE:
            result["note"] = NO_PILOTS
        return result


@dataclass(frozen=True)
class TaskAnalysis:
    """One task's e_dev analysis, or ``None`` when it has no complete block."""

    task: str
    deviation: DeviationAnalysis | None
    blocks: int
    excluded_blocks: int

    def as_dict(self) -> dict[str, Any]:
        """JSON-ready fields."""
        return {
            "task": self.task,
            "blocks": self.blocks,
            "excluded_blocks": self.excluded_blocks,
            "deviation": None if self.deviation is None else self.deviation.as_dict(),
        }


@dataclass(frozen=True)
class StudyAnalysis:
    """Everything ``demoshape analyze`` and the API report about one study."""

    data: StudyData
    tasks: tuple[TaskAnalysis, ...]
    questionnaire: tuple[ItemComparison, ...]
    bc: Mapping[str, LandingErrors] | None

    def as_dict(self) -> dict[str, Any]:
        """JSON-ready fields (participant keys are enrolment numbers as strings).

        A degenerate test (e.g. every paired difference equal) can give an infinite or NaN
        statistic; JSON has neither, so those become null.
        """
        result: dict[str, Any] = _finite(
            {
                "study": {
                    "id": self.data.study_id,
                    "name": self.data.name,
                    "protocol_checksum": self.data.protocol_checksum,
                },
                "edge_rule": self.data.binning.edge.value,
                "pilots": self.data.pilots_summary(),
                "participants": {str(k): v for k, v in sorted(self.data.participants.items())},
                "tasks": {t.task: t.as_dict() for t in self.tasks},
                "questionnaire": [item.as_dict() for item in self.questionnaire],
                "questionnaire_answers": {
                    "analysed": len(self.data.answers),
                    "excluded": self.data.excluded_answers,
                },
                "bc": None if self.bc is None else {t: bc_summary(e) for t, e in self.bc.items()},
            }
        )
        return result


def _finite(value: Any) -> Any:
    """``value`` with every non-finite float inside it replaced by ``None``."""
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    if isinstance(value, dict):
        return {k: _finite(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_finite(v) for v in value]
    return value


def landing_by_condition(
    data: StudyData, task: str
) -> dict[str, dict[int, list[float] | list[list[float]]]]:
    """One task's throws: condition -> participant -> the block's distances (over two
    features: (distance, lateral offset) pairs)."""
    result: dict[str, dict[int, list[float] | list[list[float]]]] = {}
    for block in data.blocks:
        if block.task == task:
            result.setdefault(block.condition, {})[block.participant] = block.throws()
    return result


def analysis_binning(data: StudyData) -> Binning:
    """The protocol's intervals, counting values beyond the tolerance in no interval."""
    return replace(data.binning, outside=OutsideRule.IGNORE)


def _analysis_lateral(data: StudyData) -> Binning | None:
    return None if data.lateral is None else replace(data.lateral, outside=OutsideRule.IGNORE)


def analyse_task(data: StudyData, task: str) -> TaskAnalysis:
    """§V-B.1 for one task: e_dev per participant and condition, natural vs active."""
    landing = landing_by_condition(data, task)
    blocks = sum(len(v) for v in landing.values())
    excluded = data.excluded_blocks.get(task, 0)
    if not landing:
        return TaskAnalysis(task, None, 0, excluded)
    deviation = analyse_deviation(
        landing, analysis_binning(data), data.target, _analysis_lateral(data)
    )
    return TaskAnalysis(task, deviation, blocks, excluded)


def bc_summary(errors: LandingErrors) -> dict[str, Any]:
    """§V-B.2: e_dist M and population SD per test set and condition, paired t natural - active."""
    result: dict[str, Any] = {}
    for test_set, per in errors.items():
        comparison = None
        if {"natural", "active"} <= set(per):
            comparison = paired(per["natural"], per["active"]).as_dict()
        result[test_set] = {
            "summaries": {c: summarise(v).as_dict() for c, v in per.items()},
            "comparison": comparison,
        }
    return result


def analyse_study(
    data: StudyData,
    bc: Mapping[str, LandingErrors] | None = None,
    edge_rule: EdgeRule = EdgeRule.ROBUST,
) -> StudyAnalysis:
    """The whole analysis; ``bc`` maps a task to its BC landing errors when evaluated.

    The intervals follow ``edge_rule``; the result's ``data`` carries it in its binning.
    """
    edge = EdgeRule(edge_rule)
    lateral = None if data.lateral is None else replace(data.lateral, edge=edge)
    data = replace(data, binning=replace(data.binning, edge=edge), lateral=lateral)
    responses = [
        QuestionnaireResponse(a.participant, a.first_condition, a.answers) for a in data.answers
    ]
    return StudyAnalysis(
        data,
        tuple(analyse_task(data, task) for task in data.tasks),
        tuple(analyse_questionnaire(responses)),
        bc,
    )
