"""The analysis's answer (``GET /api/studies/{id}/analysis``) as a response model.

The analysis builds plain dicts (:meth:`~demoshape.analysis.study_analysis.StudyAnalysis.as_dict`,
shared with ``demoshape analyze --json``); these models type them in the OpenAPI document and
check them on the way out. The answer's bytes stay those of the dicts: the fields are in their
order, a number keeps its type (:data:`Real`: a float is not made an int, nor an int a float),
an optional key the analysis leaves out stays out (the route answers with
``response_model_exclude_unset``), and a key no model names is an error (``extra="forbid"``),
not a silent loss. The price: a field added to the analysis needs its line here too.
"""

from __future__ import annotations

from typing import Annotated

from pydantic import BaseModel, ConfigDict, Field, WithJsonSchema

Real = Annotated[int | float, WithJsonSchema({"type": "number"})]
"""A number as the analysis computed it (``int | float`` keeps its type in the answer)."""


class _Out(BaseModel):
    model_config = ConfigDict(extra="forbid")


class AnalysedStudyOut(_Out):
    """The study analysed."""

    id: int
    name: str
    protocol_checksum: str


class PilotsOut(_Out):
    """The pilot mode, how many pilots the study has and how many are analysed."""

    mode: str = Field(description="`exclude`, `separate` or `include`.")
    in_study: int
    analysed: int
    note: str | None = Field(
        default=None, description="Why no pilot is analysed (present only then)."
    )


class SummaryOut(_Out):
    """Mean and population SD of a sample (null mean or SD: not finite)."""

    mean: Real | None
    sd: Real | None
    n: int


class ComparisonOut(_Out):
    """A t-test natural vs active with Cohen's d; a degenerate test has null statistics."""

    t: Real | None
    df: Real | None
    p: Real | None
    cohens_d: Real | None


class BinningOut(_Out):
    """The intervals a feature's values were counted in."""

    low: Real
    high: Real
    interval: Real
    tolerance: Real
    outside: str
    edge: str


class DeviationOut(_Out):
    """e_dev per condition and participant (keys: enrolment numbers as strings), its
    summaries and the paired comparison."""

    lateral_binning: BinningOut | None = Field(
        default=None, description="Over two features: the lateral intervals (present only then)."
    )
    binning: BinningOut
    sd: str
    cohens_d: str
    deviations: dict[str, dict[str, Real | None]]
    uncounted: dict[str, int]
    summaries: dict[str, SummaryOut]
    paired_participants: list[int]
    comparison: ComparisonOut | None


class TaskAnalysisOut(_Out):
    """One task's e_dev analysis (``deviation`` null: no complete block)."""

    task: str
    blocks: int
    excluded_blocks: int
    deviation: DeviationOut | None


class ComparedGroupsOut(_Out):
    """Two groups' summaries and their comparison (null: too few to test)."""

    summaries: dict[str, SummaryOut]
    comparison: ComparisonOut | None


class ItemComparisonOut(_Out):
    """One questionnaire item's scores by the condition met first, and their comparison."""

    item: str
    summaries: dict[str, SummaryOut]
    comparison: ComparisonOut | None


class QuestionnaireAnswersOut(_Out):
    """How many questionnaire answers the analysis counts, and how many were excluded."""

    analysed: int
    excluded: int


class StudyAnalysisOut(_Out):
    """A study's analysis (paper §V-B): e_dev per task, the questionnaire, BC results."""

    study: AnalysedStudyOut
    edge_rule: str
    pilots: PilotsOut
    participants: dict[str, str] = Field(description="Enrolment number -> participant code.")
    tasks: dict[str, TaskAnalysisOut]
    questionnaire: list[ItemComparisonOut]
    questionnaire_answers: QuestionnaireAnswersOut
    bc: dict[str, dict[str, ComparedGroupsOut]] | None = Field(
        description="Per task and BC test set, e_dist by condition (null: not evaluated)."
    )
