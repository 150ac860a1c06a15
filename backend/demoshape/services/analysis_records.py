"""The records the analysis (paper §V-B) and behavioural cloning (§IV-B.5) need, from the DB.

Only complete blocks count (the protocol's number of valid, non-voided demonstrations), and
only of participants who did not withdraw, as in the paper-layout export. A questionnaire
answer excluded from the analysis (with a reason) is left out and counted. The pilot mode
picks the participants first: the pilots (imported ones, told by their code) are left out by
default, analysed on their own, or pooled with the main participants.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from demoshape.analysis.study_analysis import AnswerRecord, BlockRecord, PilotMode, StudyData
from demoshape.services.context import ServiceContext
from demoshape.services.exports import (
    StudyRecords,
    block_demonstrations,
    complete_blocks,
    read_study,
)
from demoshape.services.paper_import import is_pilot_code
from demoshape.services.questionnaire_exclusions import is_excluded
from demoshape.study.session import State


def study_data(records: StudyRecords, pilots: PilotMode = PilotMode.EXCLUDE) -> StudyData:
    """The analysis input of a study read by :func:`demoshape.services.exports.read_study`,
    over the participants ``pilots`` picks."""
    protocol = records.protocol
    cells = protocol.grid_binning()
    tasks = tuple(t.id for t in protocol.tasks)
    pilot_ordinals = frozenset(p.ordinal for p in records.participants if is_pilot_code(p.code))
    chosen = [p for p in records.participants if pilots.takes(p.ordinal in pilot_ordinals)]
    blocks: list[BlockRecord] = []
    answers: list[AnswerRecord] = []
    excluded = dict.fromkeys(tasks, 0)
    excluded_answers = 0
    for p in chosen:
        withdrawn = records.states[p.id] is State.WITHDRAWN
        for condition in p.condition_order:
            for task in p.task_order:
                kept = block_demonstrations(protocol, records.demonstrations[p.id], task, condition)
                if kept is None or withdrawn:
                    excluded[task] += 1
                    continue
                distances = tuple(float(d.landing_distance_m or 0.0) for d in kept)
                lateral = None
                if protocol.lateral is not None:
                    lateral = tuple(float(d.lateral_offset_m or 0.0) for d in kept)
                blocks.append(BlockRecord(p.ordinal, task, condition, distances, lateral))
        response = records.answers.get(p.id)
        if response is not None and not withdrawn and is_excluded(records.exclusions[p.id]):
            excluded_answers += 1
        elif response is not None and not withdrawn:
            scores = {str(k): float(v) for k, v in response[0].items()}
            answers.append(AnswerRecord(p.ordinal, str(p.condition_order[0]), scores))
    return StudyData(
        study_id=records.study_id,
        name=records.name,
        protocol_checksum=records.protocol_checksum,
        tasks=tasks,
        binning=protocol.binning(),
        target=protocol.target_counts(),
        participants={p.ordinal: p.code for p in chosen},
        blocks=tuple(blocks),
        answers=tuple(answers),
        excluded_blocks=excluded,
        excluded_answers=excluded_answers,
        pilots=pilot_ordinals,
        pilot_mode=pilots,
        lateral=None if cells is None else cells.second,
    )


def read_study_data(
    context: ServiceContext, study_id: int, pilots: PilotMode = PilotMode.EXCLUDE
) -> StudyData:
    """Read a study and build its analysis input (NotFoundError for an unknown id)."""
    return study_data(read_study(context, study_id), PilotMode(pilots))


@dataclass(frozen=True, eq=False)
class TrainingDemonstration:
    """A stored demonstration as behavioural cloning reads it (x_targ = its landing)."""

    participant: int
    landing_distance: float
    joints: NDArray[np.float64]
    hand: NDArray[np.float64]


def training_pools(
    records: StudyRecords,
) -> dict[str, dict[str, list[TrainingDemonstration]]]:
    """Per task and condition, the complete blocks' demonstrations that have trajectories."""
    pools: dict[str, dict[str, list[TrainingDemonstration]]] = {}
    for p, task, condition, kept in complete_blocks(records):
        for d in kept:
            if d.joints is None or d.hand_poses is None:
                continue
            pools.setdefault(task, {}).setdefault(condition, []).append(
                TrainingDemonstration(
                    p.ordinal,
                    float(d.landing_distance_m or 0.0),
                    np.asarray(d.joints, dtype=np.float64),
                    np.asarray(d.hand_poses, dtype=np.float64),
                )
            )
    return pools
