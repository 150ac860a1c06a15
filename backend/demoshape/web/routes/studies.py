"""Studies: create (preset or protocol), list, replace the protocol, enrol, export."""

from __future__ import annotations

import json
from typing import Annotated, Literal

from fastapi import APIRouter, Query, Response

from demoshape.study import export
from demoshape.study.service import DemographicsInput, OrderOverride
from demoshape.web.convert import participant_out, study_out
from demoshape.web.deps import Experimenter, ServiceDep, SettingsDep
from demoshape.web.routes.ids import StudyId
from demoshape.web.schemas import ParticipantIn, ParticipantOut, ProtocolIn, StudyIn, StudyOut

router = APIRouter(prefix="/api/studies", tags=["studies"], dependencies=[Experimenter])


@router.post("", status_code=201)
def create_study(body: StudyIn, service: ServiceDep) -> StudyOut:
    """Create a study from the ``paper-ballthrow`` preset or a protocol; solves its planner."""
    info = service.create_study(body.resolved_protocol(), body.name)
    return study_out(info.study, info.version, enrolled=False)


@router.get("")
def list_studies(service: ServiceDep) -> list[StudyOut]:
    """Every study."""
    return [study_out(i.study, i.version, i.participants > 0) for i in service.studies()]


@router.get("/{study_id}")
def get_study(study_id: StudyId, service: ServiceDep) -> StudyOut:
    """One study with its current protocol."""
    info = service.study(study_id)
    return study_out(info.study, info.version, info.participants > 0)


@router.put("/{study_id}/protocol")
def replace_protocol(study_id: StudyId, body: ProtocolIn, service: ServiceDep) -> StudyOut:
    """A new protocol version; 409 once a participant is enrolled."""
    service.replace_protocol(study_id, body.protocol)
    info = service.study(study_id)
    return study_out(info.study, info.version, info.participants > 0)


@router.post("/{study_id}/participants", status_code=201)
def enrol(
    study_id: StudyId, service: ServiceDep, settings: SettingsDep, body: ParticipantIn | None = None
) -> ParticipantOut:
    """Enrol a participant: counterbalanced orders unless overridden with a reason."""
    body = body or ParticipantIn()
    override = None
    if body.condition_order is not None and body.task_order is not None:
        override = OrderOverride(
            tuple(body.condition_order), tuple(body.task_order), str(body.override_reason)
        )
    demographics = None
    if body.demographics is not None:
        demographics = DemographicsInput(**body.demographics.model_dump())
    participant = service.enrol(study_id, override, demographics)
    return participant_out(service.session(participant.id), settings.public_url)


@router.get("/{study_id}/participants")
def list_participants(
    study_id: StudyId, service: ServiceDep, settings: SettingsDep
) -> list[ParticipantOut]:
    """The study's participants in enrolment order."""
    return [participant_out(s, settings.public_url) for s in service.participants(study_id)]


_MEDIA = {"csv": "text/csv; charset=utf-8", "json": "application/json", "paper": "application/zip"}


@router.get(
    "/{study_id}/export",
    response_class=Response,
    responses={200: {"content": {media: {} for media in _MEDIA.values()}}},
)
def export_study(
    study_id: StudyId,
    service: ServiceDep,
    format: Annotated[Literal["csv", "json", "paper"], Query()] = "json",
) -> Response:
    """Long-format CSV, JSON with everything, or a zip in the paper's layout with a manifest."""
    records = export.read_study(service, study_id)
    name = f"study-{study_id}"
    if format == "csv":
        content: bytes = export.to_csv(records).encode()
        filename = f"{name}.csv"
    elif format == "json":
        content = json.dumps(export.to_json(records), indent=2).encode()
        filename = f"{name}.json"
    else:
        content = export.to_paper_zip(records)
        filename = f"{name}-paper.zip"
    return Response(
        content,
        media_type=_MEDIA[format],
        headers={"Content-Disposition": f'attachment; filename="{filename}"'},
    )
