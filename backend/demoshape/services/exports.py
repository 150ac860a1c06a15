"""Exports of a study: long-format CSV, JSON with everything, and the paper's zip layout.

Demographics are kept apart from the pseudonymous data: the JSON export holds them per
participant (null: none given), the CSV exports and the paper's layout do not. The
JSON export also holds every refused entry (open, re-entered or dismissed), so nothing a
station typed disappears without a trace, the briefings shown (step, when), and each
questionnaire answer with every decision to exclude it from the analysis or include it again
(with its reason); the CSV and the paper's layout hold stored throws. Over two features the
paper's layout gains files of the second feature beside the paper's three (and a
``second_feature`` entry in its manifest), so its one-feature zips stay as they were.
"""

from __future__ import annotations

import csv
import hashlib
import io
import json
import zipfile
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from typing import Any

from demoshape.analysis.paper_data import GRID_FILES, block_files, grid_block_files
from demoshape.core.reward import deviation
from demoshape.services import studies
from demoshape.services.context import ServiceContext
from demoshape.services.export_rows import (
    briefing_json,
    demographics_json,
    demonstration_json,
    questionnaire_json,
    refused_json,
)
from demoshape.store import refused, session_notes
from demoshape.store import repositories as repo
from demoshape.store.models import (
    BriefingShown,
    Demographics,
    Demonstration,
    Participant,
    QuestionnaireExclusion,
    RefusedEntry,
    SessionEvent,
)
from demoshape.study.protocol import Protocol
from demoshape.study.session import State, derive
from demoshape.study.steps import StepKind
from demoshape.study.text import neutralised, neutralised_json

JSON_SCHEMA = "demoshape-export/1"
PAPER_SCHEMA = "demoshape-paper-export/1"
CSV_COLUMNS = (
    "study_id",
    "participant_code",
    "participant_ordinal",
    "demonstration_id",
    "phase",
    "task",
    "condition",
    "condition_position",
    "step_index",
    "attempt",
    "landing_distance_m",
    "valid",
    "interval",
    "robot_base_position_m",
    "counts_before",
    "target_interval",
    "robot_to_target_m",
    "base_offset_m",
    "planner_name",
    "planner_checksum",
    "created_at",
    "voided_at",
    "void_reason",
    "replaces_id",
    "robot_moved_by",
    "lateral_offset_m",
    "robot_base_position_y_m",
    "target_cell",
    "recording_lost",
    "re_entered_from_step_index",
)
"""The columns; ``lateral_offset_m``, ``robot_base_position_y_m`` and ``target_cell`` are filled
for a protocol over two features (``target_cell``: the distance and lateral intervals asked
for; ``interval`` and ``target_interval`` are then cells, row-major); ``recording_lost`` says
why a throw has no trajectory although a recording for it was under way (empty: nothing was
lost); ``re_entered_from_step_index`` is the step a refused entry was typed under when the
throw re-entering it was stored in another step (empty otherwise)."""


@dataclass(frozen=True)
class StudyRecords:
    """Everything stored about one study, read in one transaction."""

    study_id: int
    name: str
    created_at: str
    protocol_version: int
    protocol_checksum: str
    protocol: Protocol
    participants: tuple[Participant, ...]
    states: dict[int, State]
    demonstrations: dict[int, list[Demonstration]]
    events: dict[int, list[SessionEvent]]
    answers: dict[int, tuple[dict[str, Any], str]]
    refused: dict[int, list[RefusedEntry]]
    briefings: dict[int, list[BriefingShown]]
    exclusions: dict[int, list[QuestionnaireExclusion]]
    demographics: dict[int, Demographics]


def read_study(context: ServiceContext, study_id: int) -> StudyRecords:
    """Read the study's records (raises NotFoundError for an unknown id)."""
    info = studies.study(context, study_id)
    with context.database.reading() as session:
        participants = tuple(repo.participants(session, study_id))
        demos: dict[int, list[Demonstration]] = {p.id: [] for p in participants}
        for demo in repo.study_demonstrations(session, study_id):
            demos[demo.participant_id].append(demo)
        events: dict[int, list[SessionEvent]] = {p.id: [] for p in participants}
        for event in repo.study_events(session, study_id):
            events[event.participant_id].append(event)
        refusals: dict[int, list[RefusedEntry]] = {p.id: [] for p in participants}
        for entry in refused.study_refused_entries(session, study_id):
            refusals[entry.participant_id].append(entry)
        briefings: dict[int, list[BriefingShown]] = {p.id: [] for p in participants}
        for shown in session_notes.study_briefings_shown(session, study_id):
            briefings[shown.participant_id].append(shown)
        exclusions: dict[int, list[QuestionnaireExclusion]] = {p.id: [] for p in participants}
        for row in session_notes.study_exclusions(session, study_id):
            exclusions[row.participant_id].append(row)
        demographics = {d.participant_id: d for d in repo.study_demographics(session, study_id)}
        answers: dict[int, tuple[dict[str, Any], str]] = {}
        for p in participants:
            response = repo.questionnaire_response(session, p.id)
            if response is not None:
                answers[p.id] = (response.answers, response.submitted_at.isoformat())
        states = {
            p.id: derive(
                context.protocol_of_participant(p),
                p,
                demos[p.id],
                events[p.id],
                p.id in answers,
                context.clock(),
            ).state
            for p in participants
        }
    return StudyRecords(
        study_id=info.id,
        name=info.name,
        created_at=info.created_at.isoformat(),
        protocol_version=info.protocol_version,
        protocol_checksum=info.protocol_checksum,
        protocol=info.protocol,
        participants=participants,
        states=states,
        demonstrations=demos,
        events=events,
        answers=answers,
        refused=refusals,
        briefings=briefings,
        exclusions=exclusions,
        demographics=demographics,
    )


def block_demonstrations(
    protocol: Protocol, demos: Sequence[Demonstration], task: str, condition: str
) -> list[Demonstration] | None:
    """A block's valid, non-voided demonstrations in order, if the block is complete."""
    kept = [
        d
        for d in demos
        if d.phase == StepKind.BLOCK.value
        and d.task == task
        and d.condition == condition
        and d.valid
        and d.voided_at is None
    ]
    return kept if len(kept) == protocol.demonstrations_per_block else None


def complete_blocks(
    records: StudyRecords,
) -> Iterator[tuple[Participant, str, str, list[Demonstration]]]:
    """(participant, task, condition, demonstrations) of every complete block of the
    participants who have not withdrawn, in enrolment order and each one's block order."""
    for p in records.participants:
        if records.states[p.id] is State.WITHDRAWN:
            continue
        for condition in p.condition_order:
            for task in p.task_order:
                kept = block_demonstrations(
                    records.protocol, records.demonstrations[p.id], task, condition
                )
                if kept is not None:
                    yield p, task, condition, kept


def _deviations(records: StudyRecords, participant: Participant) -> dict[str, dict[str, float]]:
    protocol = records.protocol
    result: dict[str, dict[str, float]] = {}
    for condition in participant.condition_order:
        for task in participant.task_order:
            kept = block_demonstrations(
                protocol, records.demonstrations[participant.id], task, condition
            )
            if kept is None:
                continue
            counts = [0] * protocol.n_cells
            for demo in kept:
                counts[int(demo.interval or 0)] += 1
            e_dev = float(deviation(counts, protocol.target_counts()))
            result.setdefault(condition, {})[task] = e_dev
    return result


def to_json(records: StudyRecords) -> dict[str, Any]:
    """Everything: study, protocol, participants, events, answers, demonstrations, decisions
    and refused entries; text stored before bidirectional controls and zero-width characters
    were refused shows them as ``<U+XXXX>``."""
    everything: dict[str, Any] = neutralised_json(_everything(records))
    return everything


def _everything(records: StudyRecords) -> dict[str, Any]:
    participants = []
    for p in records.participants:
        answers = records.answers.get(p.id)
        participants.append(
            {
                "id": p.id,
                "ordinal": p.ordinal,
                "code": p.code,
                "condition_order": p.condition_order,
                "task_order": p.task_order,
                "override_reason": p.override_reason,
                "questionnaire_order": p.questionnaire_order,
                "enrolled_at": p.enrolled_at.isoformat(),
                "state": records.states[p.id].value,
                "e_dev": _deviations(records, p),
                "demographics": demographics_json(records.demographics.get(p.id)),
                "questionnaire": questionnaire_json(answers, records.exclusions[p.id]),
                "briefings_shown": [briefing_json(b) for b in records.briefings[p.id]],
                "events": [
                    {
                        "kind": e.kind,
                        "step_index": e.step_index,
                        "reason": e.reason,
                        "created_at": e.created_at.isoformat(),
                    }
                    for e in records.events[p.id]
                ],
                "demonstrations": [demonstration_json(d) for d in records.demonstrations[p.id]],
                "refused_entries": [refused_json(e) for e in records.refused[p.id]],
            }
        )
    return {
        "schema_version": JSON_SCHEMA,
        "study": {"id": records.study_id, "name": records.name, "created_at": records.created_at},
        "protocol": {
            "version": records.protocol_version,
            "checksum": records.protocol_checksum,
            "body": records.protocol.model_dump(mode="json"),
        },
        "participants": participants,
    }


_FORMULA_STARTS = ("=", "+", "-", "@")


def spreadsheet_text(value: str) -> str:
    """A free-text cell a spreadsheet will not evaluate: ``'`` before a formula's start, and
    bidirectional controls and zero-width characters (in text stored before they were
    refused) written as ``<U+XXXX>``.

    Only text cells (codes, names, reasons) go through this, never a number: a negative
    position stays a number for the analysis that reads the file back.
    """
    value = neutralised(value)
    if value.startswith(("\t", "\r")) or value.lstrip().startswith(_FORMULA_STARTS):
        return "'" + value
    return value


def _number(value: float | None) -> str:
    return "" if value is None else repr(value)


def to_csv(records: StudyRecords) -> str:
    """One row per demonstration (practice, invalid and voided ones included); free-text
    cells that a spreadsheet would evaluate as a formula start with ``'``."""
    out = io.StringIO()
    writer = csv.writer(out, lineterminator="\n")
    writer.writerow(CSV_COLUMNS)
    for p in records.participants:
        for d in records.demonstrations[p.id]:
            position = p.condition_order.index(d.condition) + 1 if d.condition else ""
            writer.writerow(
                [
                    records.study_id,
                    spreadsheet_text(p.code),
                    p.ordinal,
                    d.id,
                    spreadsheet_text(d.phase),
                    spreadsheet_text(d.task),
                    spreadsheet_text(d.condition or ""),
                    position,
                    d.step_index,
                    d.attempt,
                    "" if d.landing_distance_m is None else repr(d.landing_distance_m),
                    int(d.valid),
                    "" if d.interval is None else d.interval,
                    repr(d.robot_base_position_m),
                    "" if d.counts_before is None else " ".join(map(str, d.counts_before)),
                    "" if d.target_interval is None else d.target_interval,
                    "" if d.robot_to_target_m is None else repr(d.robot_to_target_m),
                    "" if d.base_offset_m is None else repr(d.base_offset_m),
                    spreadsheet_text(d.planner_name or ""),
                    spreadsheet_text(d.planner_checksum or ""),
                    d.created_at.isoformat(),
                    d.voided_at.isoformat() if d.voided_at else "",
                    spreadsheet_text(d.void_reason or ""),
                    d.replaces_id or "",
                    d.robot_moved_by,
                    _number(d.lateral_offset_m),
                    _number(d.robot_base_position_y_m),
                    "" if d.target_cell is None else " ".join(map(str, d.target_cell)),
                    d.recording_lost or "",
                    "" if d.re_entered_from_step_index is None else d.re_entered_from_step_index,
                ]
            )
    return out.getvalue()


def paper_files(records: StudyRecords) -> dict[str, bytes]:
    """The paper's layout: ``<task>/<condition>/landing_dists_sub_K.csv`` and trajectories.

    K is the participant's enrolment number; only complete blocks of participants who have
    not withdrawn are written; trajectory files only when every demonstration has both. Over
    two features each block also has its lateral offsets, the robot's y and (active blocks)
    the cells asked for, in files of the same spirit (``analysis.paper_data.GRID_FILES``); over
    one feature the files are the paper's three and nothing else.
    """
    files: dict[str, bytes] = {}
    two_features = records.protocol.lateral is not None
    for p, task, condition, kept in complete_blocks(records):
        complete = all(d.joints is not None and d.hand_poses is not None for d in kept)
        block = block_files(
            p.ordinal,
            [float(d.landing_distance_m or 0.0) for d in kept],
            [d.joints or [] for d in kept] if complete else None,
            [d.hand_poses or [] for d in kept] if complete else None,
        )
        if two_features:
            block |= _second_feature(p.ordinal, kept)
        for name, text in block.items():
            files[f"{task}/{condition}/{name}"] = text.encode()
    return files


def _second_feature(ordinal: int, kept: Sequence[Demonstration]) -> dict[str, str]:
    cells = [d.target_cell for d in kept]
    return grid_block_files(
        ordinal,
        [float(d.lateral_offset_m or 0.0) for d in kept],
        [float(d.robot_base_position_y_m or 0.0) for d in kept],
        None if None in cells else [(int(c[0]), int(c[1])) for c in cells if c is not None],
    )


def to_paper_zip(records: StudyRecords) -> bytes:
    """A zip of :func:`paper_files` with ``manifest.json`` (schema, checksums of everything)."""
    files = paper_files(records)
    manifest = {
        "schema_version": PAPER_SCHEMA,
        "study_id": records.study_id,
        "protocol_version": records.protocol_version,
        "protocol_checksum": records.protocol_checksum,
        "participants": {
            str(p.ordinal): p.code
            for p in records.participants
            if records.states[p.id] is not State.WITHDRAWN
        },
        "files": {path: hashlib.sha256(data).hexdigest() for path, data in sorted(files.items())},
    }
    if records.protocol.lateral is not None:
        manifest["second_feature"] = dict(GRID_FILES)
    buffer = io.BytesIO()
    with zipfile.ZipFile(buffer, "w", zipfile.ZIP_DEFLATED) as archive:
        for path, data in sorted(files.items()):
            archive.writestr(path, data)
        archive.writestr("manifest.json", json.dumps(manifest, indent=2, sort_keys=True) + "\n")
    return buffer.getvalue()
