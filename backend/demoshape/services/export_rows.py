"""The JSON export's records, one function per kind of row."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import fields
from typing import Any

from demoshape.services.enrolment import DemographicsInput
from demoshape.store.models import (
    BriefingShown,
    Demographics,
    Demonstration,
    QuestionnaireExclusion,
    RefusedEntry,
)


def demonstration_json(demo: Demonstration) -> dict[str, Any]:
    """A demonstration with the planner's decision it was made under, and its trajectory
    (over two features: the lateral offset, the robot's y and the cell asked for;
    ``recording_lost``: why a recording under way for it broke, null when nothing was lost;
    ``re_entered_from_step_index``: the step the refused entry it re-entered was typed under,
    when it was stored in another, else null)."""
    return {
        "id": demo.id,
        "phase": demo.phase,
        "task": demo.task,
        "condition": demo.condition,
        "step_index": demo.step_index,
        "attempt": demo.attempt,
        "landing_distance_m": demo.landing_distance_m,
        "valid": demo.valid,
        "interval": demo.interval,
        "robot_base_position_m": demo.robot_base_position_m,
        "robot_moved_by": demo.robot_moved_by,
        "recording_lost": demo.recording_lost,
        "re_entered_from_step_index": demo.re_entered_from_step_index,
        "lateral_offset_m": demo.lateral_offset_m,
        "robot_base_position_y_m": demo.robot_base_position_y_m,
        "decision": {
            "counts_before": demo.counts_before,
            "target_interval": demo.target_interval,
            "target_cell": demo.target_cell,
            "robot_to_target_m": demo.robot_to_target_m,
            "base_offset_m": demo.base_offset_m,
            "planner_name": demo.planner_name,
            "planner_checksum": demo.planner_checksum,
            "planner_belief": demo.planner_belief,
        },
        "joints": demo.joints,
        "hand_poses": demo.hand_poses,
        "created_at": demo.created_at.isoformat(),
        "voided_at": demo.voided_at.isoformat() if demo.voided_at else None,
        "void_reason": demo.void_reason,
        "replaces_id": demo.replaces_id,
    }


def refused_json(entry: RefusedEntry) -> dict[str, Any]:
    """A refused entry, open or closed (over two features with the lateral offset typed and the
    robot's y; null over one)."""
    return {
        "id": entry.id,
        "key": entry.idempotency_key,
        "landing_distance_m": entry.landing_distance_m,
        "robot_base_position_m": entry.robot_base_position_m,
        "lateral_offset_m": entry.lateral_offset_m,
        "robot_base_position_y_m": entry.robot_base_position_y_m,
        "instruction": entry.instruction,
        "station": entry.station,
        "status": entry.status,
        "reason": entry.reason,
        "typed_at": entry.typed_at.isoformat(),
        "created_at": entry.created_at.isoformat(),
        "closed_at": entry.closed_at.isoformat() if entry.closed_at else None,
        "resolution": entry.resolution,
        "dismiss_reason": entry.dismiss_reason,
        "demonstration_id": entry.demonstration_id,
    }


def demographics_json(given: Demographics | None) -> dict[str, str | None] | None:
    """The demographics typed at enrolment, field by field as enrolment takes them (``None``:
    none were given)."""
    if given is None:
        return None
    return {field.name: getattr(given, field.name) for field in fields(DemographicsInput)}


def questionnaire_json(
    answers: tuple[dict[str, Any], str] | None, decisions: Sequence[QuestionnaireExclusion]
) -> dict[str, Any] | None:
    """A questionnaire answer (with when it was submitted), whether it is excluded from the
    analysis now, and every decision on it with its reason; ``None`` when not answered."""
    if answers is None:
        return None
    return {
        "answers": answers[0],
        "submitted_at": answers[1],
        "excluded": bool(decisions) and decisions[-1].excluded,
        "exclusions": [
            {
                "excluded": d.excluded,
                "reason": d.reason,
                "decided_by": d.decided_by,
                "created_at": d.created_at.isoformat(),
            }
            for d in decisions
        ],
    }


def briefing_json(shown: BriefingShown) -> dict[str, Any]:
    """A briefing shown: at which step, of which condition, when."""
    return {
        "step_index": shown.step_index,
        "condition": shown.condition,
        "shown_at": shown.shown_at.isoformat(),
    }
