"""Domain records to response bodies, built field by field (a throw's measurement by name).

Where a response's fields are a value's own attributes and the route is not on a station's
path (health, tokens), the route lets pydantic read them with ``from_attributes``. These
bodies are renamed, nested or computed, and the session's and the submission's are on every
station's path: built once, field by field (about half the cost of ``from_attributes``
measured on a decision), and sent without re-validation, they are the submission's measured
fast path.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import asdict
from typing import Any, Literal

from demoshape.services.sessions import ParticipantDetail
from demoshape.services.studies import StudyInfo
from demoshape.station.orders import RobotStatus
from demoshape.study.instructions import Instruction
from demoshape.study.planner_state import PlannerStatus
from demoshape.study.records import MovedBy, RecordingLost, measured
from demoshape.study.session import StepStatus
from demoshape.study.shapes import DemonstrationRecord, ParticipantRecord
from demoshape.study.snapshot import SessionSnapshot
from demoshape.web.participant_schemas import DemographicsOut, ParticipantDetailOut
from demoshape.web.robot_schemas import RecordingLostOut, RobotOut
from demoshape.web.schemas import (
    DecisionOut,
    DemonstrationOut,
    FamiliarisationOut,
    InstructionOut,
    ParticipantOut,
    SessionOut,
    StepOut,
)
from demoshape.web.study_schemas import ParticipantCountsOut, PlannerStatusOut, StudyOut


def study_out(info: StudyInfo) -> StudyOut:
    """A study with its current protocol (frozen once a participant is enrolled)."""
    return StudyOut(
        id=info.id,
        name=info.name,
        created_at=info.created_at,
        protocol_version=info.protocol_version,
        protocol_checksum=info.protocol_checksum,
        protocol=info.protocol_body,
        frozen=info.participants > 0,
        archived=info.archived_at is not None,
        archived_at=info.archived_at,
        participants=ParticipantCountsOut(**asdict(info.counts)),
        planner=planner_out(info.planner),
    )


def planner_out(status: PlannerStatus) -> PlannerStatusOut:
    """A planner's state."""
    return PlannerStatusOut(
        state=status.state, detail=status.detail, retry_after_s=status.retry_after_s
    )


def questionnaire_url(public_url: str, participant: ParticipantRecord) -> str:
    """The link that opens this participant's questionnaire (and nothing else)."""
    return f"{public_url.rstrip('/')}/questionnaire/{participant.questionnaire_token}"


def participant_out(snapshot: SessionSnapshot, public_url: str) -> ParticipantOut:
    """A participant with their orders and questionnaire link."""
    p = snapshot.participant
    return ParticipantOut(
        id=p.id,
        study_id=p.study_id,
        ordinal=p.ordinal,
        code=p.code,
        condition_order=list(p.condition_order),
        task_order=list(p.task_order),
        override_reason=p.override_reason,
        questionnaire_order=list(p.questionnaire_order),
        questionnaire_url=questionnaire_url(public_url, p),
        questionnaire_token=p.questionnaire_token,
        enrolled_at=p.enrolled_at,
        state=snapshot.view.state.value,
    )


def participant_detail_out(detail: ParticipantDetail, public_url: str) -> ParticipantDetailOut:
    """A participant with their orders, questionnaire link and demographics."""
    given = detail.demographics
    return ParticipantDetailOut(
        **participant_out(detail.snapshot, public_url).model_dump(),
        demographics=None
        if given is None
        else DemographicsOut.model_validate(given, from_attributes=True),
    )


def _lost(recording_lost: str | None) -> RecordingLostOut | None:
    return None if recording_lost is None else RecordingLost(recording_lost)


def demonstration_out(demo: DemonstrationRecord) -> DemonstrationOut:
    """A stored demonstration with its decision."""
    return DemonstrationOut(
        id=demo.id,
        participant_id=demo.participant_id,
        phase=demo.phase,
        task=demo.task,
        condition=demo.condition,
        step_index=demo.step_index,
        attempt=demo.attempt,
        **measured(demo),
        valid=demo.valid,
        interval=demo.interval,
        robot_moved_by=MovedBy(demo.robot_moved_by),
        recording_lost=_lost(demo.recording_lost),
        re_entered_from_step_index=demo.re_entered_from_step_index,
        decision=DecisionOut(
            counts_before=demo.counts_before,
            target_interval=demo.target_interval,
            target_cell=None if demo.target_cell is None else _cell(demo.target_cell),
            robot_to_target_m=demo.robot_to_target_m,
            base_offset_m=demo.base_offset_m,
            planner_name=demo.planner_name,
            planner_checksum=demo.planner_checksum,
            planner_belief=demo.planner_belief,
        ),
        has_trajectory=demo.has_trajectory,
        created_at=demo.created_at,
        voided_at=demo.voided_at,
        void_reason=demo.void_reason,
        replaces_id=demo.replaces_id,
    )


def _cell(cell: Sequence[Any]) -> tuple[int, int]:
    return int(cell[0]), int(cell[1])


def instruction_out(instruction: Instruction) -> InstructionOut:
    """The next instruction, with the direction the robot has to move in."""
    offset = instruction.base_offset_m
    move: Literal["forward", "backward", "stay"] | None = None
    if offset is not None:
        move = "stay" if abs(offset) < 1e-9 else ("forward" if offset > 0 else "backward")
    fam = instruction.familiarisation
    return InstructionOut(
        state=instruction.state,
        step_index=instruction.step_index,
        task=instruction.task,
        condition=instruction.condition,
        demonstration_number=instruction.demonstration_number,
        demonstrations_needed=instruction.demonstrations_needed,
        counts=None if instruction.counts is None else list(instruction.counts),
        target_interval=instruction.target_interval,
        target_interval_m=instruction.target_interval_m,
        base_position_m=instruction.base_position_m,
        base_offset_m=offset,
        move=move,
        toward_target_area=instruction.toward_target_area,
        robot_to_target_m=instruction.robot_to_target_m,
        clamped=instruction.clamped,
        planner_name=instruction.planner_name,
        planner_checksum=instruction.planner_checksum,
        planner_belief=instruction.planner_belief,
        familiarisation=None
        if fam is None
        else FamiliarisationOut(
            throws=fam.throws,
            consecutive_valid=fam.consecutive_valid,
            needed=fam.needed,
            started_at=fam.started_at,
            elapsed_s=fam.elapsed_s,
            time_limit_s=fam.time_limit_s,
            ended=None if fam.ended is None else fam.ended.value,
        ),
        target_cell=instruction.target_cell,
        target_lateral_m=instruction.target_lateral_m,
        base_position_y_m=instruction.base_position_y_m,
        base_offset_y_m=instruction.base_offset_y_m,
        robot_to_target_y_m=instruction.robot_to_target_y_m,
        planner=None if instruction.planner_wait is None else planner_out(instruction.planner_wait),
    )


def _step_out(status: StepStatus) -> StepOut:
    return StepOut(
        index=status.step.index,
        kind=status.step.kind.value,
        task=status.step.task,
        condition=status.step.condition,
        complete=status.complete,
        valid=status.valid,
        attempts=status.attempts,
        counts=None if status.counts is None else list(status.counts),
        deviation=status.deviation,
    )


def robot_out(status: RobotStatus | None) -> RobotOut | None:
    """The station's robot as a session shows it (None: no robot attached)."""
    if status is None:
        return None
    return RobotOut.model_validate(asdict(status))


def session_out(snapshot: SessionSnapshot, robot: RobotStatus | None = None) -> SessionOut:
    """The session's state, progress and next instruction, and the station's robot."""
    view = snapshot.view
    return SessionOut(
        participant_id=snapshot.participant.id,
        code=snapshot.participant.code,
        state=view.state.value,
        current_step=None if view.current is None else _step_out(view.current),
        steps=[_step_out(s) for s in view.steps],
        robot_base_position_m=view.robot_base_position_m,
        robot_base_position_y_m=view.robot_base_position_y_m,
        next=instruction_out(snapshot.instruction),
        version=snapshot.version,
        robot=robot_out(robot),
    )
