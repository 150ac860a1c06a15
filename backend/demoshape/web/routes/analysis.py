"""A study's analysis (paper §V-B, figure 6): e_dev, the questionnaire and BC results."""

from __future__ import annotations

from typing import Annotated, Any

from fastapi import APIRouter, HTTPException, Query

from demoshape.analysis.study_analysis import PilotMode, analyse_study
from demoshape.core.binning import EdgeRule
from demoshape.services import bc_files
from demoshape.services.analysis_records import read_study_data
from demoshape.web.analysis_schemas import StudyAnalysisOut
from demoshape.web.deps import ContextDep, Experimenter
from demoshape.web.routes.ids import StudyId
from demoshape.web.routing import ApiRoute

router = APIRouter(
    prefix="/api/studies", tags=["analysis"], dependencies=[Experimenter], route_class=ApiRoute
)


@router.get(
    "/{study_id}/analysis", response_model=StudyAnalysisOut, response_model_exclude_unset=True
)
def study_analysis(
    study_id: StudyId,
    context: ContextDep,
    edge_rule: Annotated[
        EdgeRule,
        Query(
            description="A throw on an interval edge: `robust` counts it in the interval the "
            "edge opens; `truncate` is the paper's floating-point arithmetic, which gives its "
            "printed backward table."
        ),
    ] = EdgeRule.ROBUST,
    pilots: Annotated[
        PilotMode,
        Query(
            description="The pilot participants (imported with `--include-pilot`): left out, "
            "analysed on their own (`separate`) or pooled with the others (`include`)."
        ),
    ] = PilotMode.EXCLUDE,
) -> dict[str, Any]:
    """Per task e_dev per participant and condition, M and population SD, paired t-test and
    Cohen's d; the questionnaire by the condition met first; BC landing errors when
    ``demoshape evaluate-bc`` ran on the study's default models folder. The result names
    its ``edge_rule`` and its ``pilots`` (mode, how many in the study and analysed)."""
    data = read_study_data(context, study_id, pilots)
    models = bc_files.default_models_dir(context.data_dir, study_id)
    bc = None
    if (models / bc_files.EVALUATION).is_file():
        try:
            bc = bc_files.read_evaluation(models, study_id, data.name)
        except bc_files.BCRunError as exc:
            raise HTTPException(500, f"the stored BC evaluation is unusable: {exc}") from exc
    return analyse_study(data, bc, edge_rule).as_dict()
