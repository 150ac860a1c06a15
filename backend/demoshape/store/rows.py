"""Rows built from the domain's values: a demonstration's row is made here and nowhere else.

A throw, the re-entry of a corrected throw and an imported throw all arrive as a
:class:`~demoshape.study.entries.Entry`; the columns the store adds (the participant, the
time, the idempotency key, the row it replaces) are the arguments, and the throw's
measurement columns take ``records.Measurement``'s fields by name (``Entry.measurement``).
"""

from __future__ import annotations

from datetime import datetime

from demoshape.store.models import Demonstration
from demoshape.study.entries import Entry


def _rows(values: tuple[tuple[float, ...], ...] | None) -> list[list[float]] | None:
    return None if values is None else [list(row) for row in values]


def demonstration_row(
    participant_id: int,
    entry: Entry,
    created_at: datetime,
    idempotency_key: str | None = None,
    replaces_id: int | None = None,
    request_sha256: str | None = None,
) -> Demonstration:
    """The new row of ``entry`` (not yet added to a session); ``request_sha256`` is the
    fingerprint of the throw as submitted, when the server added to it (default: the
    entry's throw's)."""
    step, throw, decision = entry.step, entry.throw, entry.decision
    return Demonstration(
        participant_id=participant_id,
        step_index=step.index,
        phase=step.kind.value,
        task=str(step.task),
        condition=step.condition,
        attempt=entry.attempt,
        **entry.measurement(),
        valid=entry.valid,
        interval=entry.interval,
        robot_moved_by=entry.robot_moved_by.value,
        counts_before=None if decision.counts_before is None else list(decision.counts_before),
        target_interval=decision.target_interval,
        robot_to_target_m=decision.robot_to_target_m,
        base_offset_m=decision.base_offset_m,
        planner_name=decision.planner_name,
        planner_checksum=decision.planner_checksum,
        planner_belief=None if decision.planner_belief is None else dict(decision.planner_belief),
        has_trajectory=throw.joints is not None,
        joints=_rows(throw.joints),
        hand_poses=_rows(throw.hand_poses),
        created_at=created_at,
        idempotency_key=idempotency_key,
        request_sha256=request_sha256 or throw.fingerprint(),
        replaces_id=replaces_id,
        target_cell=None if decision.target_cell is None else list(decision.target_cell),
        recording_lost=None if entry.recording_lost is None else entry.recording_lost.value,
        re_entered_from_step_index=entry.re_entered_from_step_index,
    )
