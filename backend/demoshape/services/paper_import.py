"""Import the paper's published demonstrations into a study (paper §IV-B, ``shared/README.md``).

The design and its trade-offs: ``docs/design/services-paper_import.md``.
"""

from __future__ import annotations

import re
import secrets
from dataclasses import dataclass
from pathlib import Path

from sqlalchemy.orm import Session

from demoshape.analysis.paper_data import ParticipantData, read_paper_data
from demoshape.services import planners
from demoshape.services.context import ServiceContext
from demoshape.services.studies import claim_name
from demoshape.store.models import Demonstration, Participant, ProtocolVersion, SessionEvent, Study
from demoshape.store.rows import demonstration_row
from demoshape.study.entries import Entry, InstructionGiven
from demoshape.study.errors import InvalidInputError
from demoshape.study.names import checked_name
from demoshape.study.protocol import Protocol, paper_ballthrow
from demoshape.study.records import Throw, check_throw, classify
from demoshape.study.session import EventKind
from demoshape.study.steps import Step, StepKind, plan_steps

IMPORT_REASON = "imported from the paper's published data"
# Pilots' numbers may repeat the main participants': their enrolment numbers start here.
PILOT_ORDINALS = 1001
_PILOT_CODE = re.compile(r"paper-s\d+-pilot-\d+")


@dataclass(frozen=True)
class ImportReport:
    """What an import stored."""

    study_id: int
    study_name: str
    task: str
    participants: int
    pilots: int
    demonstrations: int
    invalid: int
    protocol_checksum: str

    def as_dict(self) -> dict[str, int | str]:
        """JSON-ready fields."""
        return dict(self.__dict__)


def participant_code(study_id: int, number: int, pilot: bool) -> str:
    """The code of the paper's participant (or pilot) ``number`` imported into a study."""
    return f"paper-s{study_id}-{'pilot' if pilot else 'sub'}-{number:02d}"


def is_pilot_code(code: str) -> bool:
    """Whether a participant's code is that of an imported pilot."""
    return _PILOT_CODE.fullmatch(code) is not None


def import_protocol(task: str) -> Protocol:
    """The ``paper-ballthrow`` preset for one task, without the questionnaire."""
    preset = paper_ballthrow()
    tasks = [t for t in preset.tasks if t.id == task]
    if not tasks:
        known = ", ".join(t.id for t in preset.tasks)
        raise InvalidInputError("task", f"the paper's tasks are {known}, not {task!r}")
    body = preset.model_dump(mode="json") | {
        "name": f"{preset.name} ({task} task, {IMPORT_REASON})",
        "tasks": [tasks[0].model_dump(mode="json")],
        "questionnaire": None,
    }
    return Protocol.model_validate(body)


def task_folder(path: Path, task: str) -> Path:
    """``path/<task>`` when it exists, else ``path`` itself (already a task folder)."""
    nested = Path(path) / task
    return nested if nested.is_dir() else Path(path)


def import_paper_data(
    context: ServiceContext,
    path: Path,
    task: str = "forward",
    study_name: str | None = None,
    include_pilot: bool = False,
) -> ImportReport:
    """Import the task folder under ``path`` into a new study named ``study_name``.

    Raises ``PaperDataError`` for a malformed or missing file, :class:`StateConflictError`
    when a study of that name exists, :class:`InvalidInputError` for an unknown task or a
    throw the protocol refuses; in every case nothing is stored.
    """
    protocol = import_protocol(task)
    dataset = read_paper_data(task_folder(path, task), include_pilot=include_pilot)
    name = checked_name(study_name or f"paper-ballthrow-{task}", "study_name")
    people = sorted(dataset.participants, key=lambda p: (p.pilot, p.participant))
    numbers = sorted({(p.pilot, p.participant) for p in people})
    prepared = planners.prepare(protocol, context.data_dir)
    with context.database.writing() as session:
        claim_name(session, name, name)
        now = context.clock()
        study = Study(name=name, created_at=now)
        session.add(study)
        session.flush()
        version = ProtocolVersion(
            study_id=study.id,
            version=1,
            body=prepared.model_dump(mode="json"),
            checksum=prepared.checksum(),
            created_at=now,
        )
        session.add(version)
        session.flush()
        importer = _Importer(context, session, prepared, study, version)
        demonstrations = invalid = 0
        pilots = 0
        for pilot, number in numbers:
            blocks = [p for p in people if (p.pilot, p.participant) == (pilot, number)]
            ordinal = PILOT_ORDINALS + pilots if pilot else number
            pilots += 1 if pilot else 0
            stored = importer.participant(ordinal, number, blocks)
            demonstrations += len(stored)
            invalid += sum(1 for d in stored if not d.valid)
        return ImportReport(
            study_id=study.id,
            study_name=name,
            task=task,
            participants=len(numbers) - pilots,
            pilots=pilots,
            demonstrations=demonstrations,
            invalid=invalid,
            protocol_checksum=version.checksum,
        )


class _Importer:
    """Adds one participant's rows to an open write transaction."""

    def __init__(
        self,
        context: ServiceContext,
        session: Session,
        protocol: Protocol,
        study: Study,
        version: ProtocolVersion,
    ) -> None:
        self.context = context
        self.session = session
        self.protocol = protocol
        self.study = study
        self.version = version
        self.conditions = list(protocol.conditions)
        self.tasks = [t.id for t in protocol.tasks]

    def participant(
        self, ordinal: int, number: int, blocks: list[ParticipantData]
    ) -> list[Demonstration]:
        """Participant K (``number``) of the paper with their blocks (one per condition)."""
        participant = Participant(
            study_id=self.study.id,
            protocol_version_id=self.version.id,
            ordinal=ordinal,
            code=participant_code(self.study.id, number, blocks[0].pilot),
            condition_order=self.conditions,
            task_order=self.tasks,
            questionnaire_order=[],
            questionnaire_token=secrets.token_urlsafe(24),
            override_reason=IMPORT_REASON,
            enrolled_at=self.context.clock(),
            lock_version=0,
        )
        self.session.add(participant)
        self.session.flush()
        steps = plan_steps(self.protocol, self.conditions, self.tasks)
        writes = 0
        for step in steps:
            if step.kind is StepKind.FAMILIARISATION:
                self.session.add(
                    SessionEvent(
                        participant_id=participant.id,
                        kind=EventKind.FAMILIARISATION_ENDED.value,
                        step_index=step.index,
                        reason=f"{IMPORT_REASON}: no practice throws were published",
                        created_at=self.context.clock(),
                    )
                )
                writes += 1
        stored: list[Demonstration] = []
        for data in blocks:
            step = next(
                s for s in steps if s.kind is StepKind.BLOCK and s.condition == data.condition
            )
            stored += self._block(participant, step, data)
        participant.lock_version = writes + len(stored)
        self.session.flush()
        return stored

    def _block(
        self, participant: Participant, step: Step, data: ParticipantData
    ) -> list[Demonstration]:
        counts = [0] * self.protocol.binning().n_bins
        rows: list[Demonstration] = []
        for attempt, demo in enumerate(data.demonstrations, start=1):
            throw = Throw(
                landing_distance_m=demo.landing_distance,
                joints=tuple(tuple(float(v) for v in row) for row in demo.joints),
                hand_poses=tuple(tuple(float(v) for v in row) for row in demo.hand),
            )
            try:
                check_throw(self.protocol, throw)
            except InvalidInputError as exc:
                where = f"{data.condition.value} sub_{data.participant} demonstration {attempt}"
                raise InvalidInputError(exc.field, f"{where}: {exc.message}") from exc
            valid, interval = classify(self.protocol, throw.landing_distance_m)
            entry = Entry(
                step=step,
                attempt=attempt,
                throw=throw,
                valid=valid,
                interval=interval,
                robot_base_position_m=self.protocol.geometry.natural_base_x,
                decision=InstructionGiven(counts_before=tuple(counts)),
            )
            row = demonstration_row(participant.id, entry, self.context.clock())
            self.session.add(row)
            rows.append(row)
            if valid and interval is not None:
                counts[interval] += 1
        return rows
