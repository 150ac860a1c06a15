"""Studies: create (preset or protocol), list, replace the protocol, enrol, export."""

from __future__ import annotations

import json
from typing import Annotated, Literal

from fastapi import APIRouter, Depends, Query, Response

from demoshape.services import enrolment, exports, questionnaire_export, sessions, studies
from demoshape.services.enrolment import DemographicsInput, OrderOverride
from demoshape.web.convert import participant_detail_out, participant_out, study_out
from demoshape.web.deps import Admin, ContextDep, Experimenter, SettingsDep
from demoshape.web.export_schemas import StudyExportOut
from demoshape.web.openapi_problems import links
from demoshape.web.participant_schemas import ParticipantDetailOut
from demoshape.web.routes.ids import StudyId
from demoshape.web.routing import ApiRoute
from demoshape.web.schemas import ParticipantIn, ParticipantOut
from demoshape.web.study_schemas import ProtocolIn, StudyIn, StudyOut, StudyPatchIn

router = APIRouter(
    prefix="/api/studies", tags=["studies"], dependencies=[Experimenter], route_class=ApiRoute
)


_STUDY = "/api/studies/{study_id}"
_OF_STUDY = {
    "GetStudy": ("get", _STUDY),
    "UpdateStudy": ("patch", _STUDY),
    "ReplaceProtocol": ("put", f"{_STUDY}/protocol"),
    "Enrol": ("post", f"{_STUDY}/participants"),
    "ListParticipants": ("get", f"{_STUDY}/participants"),
    "Export": ("get", f"{_STUDY}/export"),
    "Analysis": ("get", f"{_STUDY}/analysis"),
}
_PARTICIPANT = "/api/participants/{participant_id}"
_OF_PARTICIPANT = {
    "GetParticipant": ("get", _PARTICIPANT),
    "GetSession": ("get", f"{_PARTICIPANT}/session"),
    "SubmitDemonstration": ("post", f"{_PARTICIPANT}/demonstrations"),
    "ListDemonstrations": ("get", f"{_PARTICIPANT}/demonstrations"),
    "EndFamiliarisation": ("post", f"{_PARTICIPANT}/familiarisation/end"),
    "Pause": ("post", f"{_PARTICIPANT}/pause"),
    "Resume": ("post", f"{_PARTICIPANT}/resume"),
    "Withdraw": ("post", f"{_PARTICIPANT}/withdraw"),
}
_QUESTIONNAIRE = {
    "GetQuestionnaire": ("get", "/api/questionnaire/{token}"),
    "SubmitQuestionnaire": ("post", "/api/questionnaire/{token}"),
}


@router.post(
    "",
    status_code=201,
    dependencies=[Admin],
    responses={
        201: {"links": links("$response.body#/id", "study_id", _OF_STUDY)},
        409: {"description": "Another study has that name"},
    },
)
def create_study(body: StudyIn, context: ContextDep) -> StudyOut:
    """Create a study from a preset or a protocol; solves its planner.

    An admin's token: the protocol is the admin's to set. Names are unique (409 for one a
    study has) and not all digits (422); without a name the study takes the protocol's,
    numbered when it is taken ("... (2)"). A protocol over two features whose exact policy
    is too large for a request is created at once and its policy solved off the request
    path: ``planner.state`` is ``solving`` until it is ``ready`` (or ``failed``, with the
    reason); meanwhile the study enrols, its familiarisation and natural blocks run, and its
    active blocks wait (a throw there answers 409 with Retry-After)."""
    return study_out(studies.create_study(context, body.resolved_protocol(), body.name))


@router.get("")
def list_studies(
    context: ContextDep,
    include_archived: Annotated[
        bool, Query(description="Also list the archived studies (left out by default).")
    ] = False,
) -> list[StudyOut]:
    """Every study that is not archived (with ``include_archived=true``: every study), oldest
    first, with its participants' counts."""
    return [study_out(info) for info in studies.studies(context, include_archived)]


@router.get("/{study_id}")
def get_study(study_id: StudyId, context: ContextDep) -> StudyOut:
    """One study with its current protocol."""
    return study_out(studies.study(context, study_id))


@router.patch("/{study_id}")
def update_study(study_id: StudyId, body: StudyPatchIn, context: ContextDep) -> StudyOut:
    """Rename and/or archive (or unarchive) a study; an experimenter's token may.

    An archived study is kept whole, left out of the list and refuses enrolment (409); the
    protocol and its checksum never change here. A name another study has answers 409."""
    return study_out(studies.update_study(context, study_id, body.name, body.archived))


def replaceable_study(study_id: StudyId, context: ContextDep) -> int:
    """The study whose protocol a request replaces; 404 when there is none and 409 once a
    participant is enrolled, answered before the body is read, whatever it holds."""
    studies.check_replaceable(context, study_id)
    return study_id


@router.put("/{study_id}/protocol", dependencies=[Admin])
def replace_protocol(
    study_id: Annotated[int, Depends(replaceable_study)], body: ProtocolIn, context: ContextDep
) -> StudyOut:
    """A new protocol version (an admin's token), from a preset or given whole; 404 for no
    such study and 409 once a participant is enrolled, whatever the body. Its planner is
    prepared as the study's creation prepares it (``planner.state``)."""
    return study_out(studies.replace_protocol(context, study_id, body.resolved_protocol()))


@router.post(
    "/{study_id}/participants",
    status_code=201,
    responses={
        201: {
            "links": links("$response.body#/id", "participant_id", _OF_PARTICIPANT)
            | links("$response.body#/questionnaire_token", "token", _QUESTIONNAIRE)
        }
    },
)
def enrol(
    study_id: StudyId, context: ContextDep, settings: SettingsDep, body: ParticipantIn | None = None
) -> ParticipantDetailOut:
    """Enrol a participant: counterbalanced orders unless overridden with a reason (409 when
    the study is archived); the answer holds the demographics as stored."""
    body = body or ParticipantIn()
    override = None
    if body.condition_order is not None and body.task_order is not None:
        override = OrderOverride(
            tuple(body.condition_order), tuple(body.task_order), str(body.override_reason)
        )
    demographics = None
    if body.demographics is not None:
        demographics = DemographicsInput(**body.demographics.model_dump())
    enrolled = enrolment.enrol(context, study_id, override, demographics)
    return participant_detail_out(sessions.participant(context, enrolled.id), settings.public_url)


@router.get("/{study_id}/participants")
def list_participants(
    study_id: StudyId, context: ContextDep, settings: SettingsDep
) -> list[ParticipantOut]:
    """The study's participants in enrolment order."""
    snapshots = sessions.participants(context, study_id)
    return [participant_out(s, settings.public_url) for s in snapshots]


_CSV = "text/csv; charset=utf-8"
_MEDIA = {
    "csv": _CSV,
    "json": "application/json",
    "paper": "application/zip",
    "questionnaire": _CSV,
}


@router.get(
    "/{study_id}/export",
    response_class=Response,
    responses={
        200: {
            "model": StudyExportOut,
            "description": "The export; with `format=json` the body is a `StudyExportOut`.",
            "content": {media: {} for media in _MEDIA.values()},
        }
    },
)
def export_study(
    study_id: StudyId,
    context: ContextDep,
    format: Annotated[Literal["csv", "json", "paper", "questionnaire"], Query()] = "json",
) -> Response:
    """Long-format CSV, JSON with everything, a zip in the paper's layout with a manifest, or
    the questionnaire answers as CSV (with each answer's exclusion from the analysis)."""
    records = exports.read_study(context, study_id)
    name = f"study-{study_id}"
    if format == "csv":
        content: bytes = exports.to_csv(records).encode()
        filename = f"{name}.csv"
    elif format == "questionnaire":
        content = questionnaire_export.to_questionnaire_csv(records).encode()
        filename = f"{name}-questionnaire.csv"
    elif format == "json":
        content = json.dumps(exports.to_json(records), indent=2).encode()
        filename = f"{name}.json"
    else:
        content = exports.to_paper_zip(records)
        filename = f"{name}-paper.zip"
    return Response(
        content,
        media_type=_MEDIA[format],
        headers={"Content-Disposition": f'attachment; filename="{filename}"'},
    )
