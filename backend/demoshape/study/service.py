"""The study's use cases, each one database transaction: create, enrol, record, correct, ...

Every write to a participant's session reads the participant's lock version inside a write
transaction (holding the row), derives the state from their records (the cached ones when the
row says they are current, else the database's), checks the step is allowed, appends its rows
and advances the lock version, so two writers acting on the same participant at once cannot
both succeed. Once committed, the records and the session after the write are cached.
"""

from __future__ import annotations

import random
import secrets
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from datetime import datetime
from pathlib import Path

from sqlalchemy.orm import Session

from demoshape.planning.base import Planner
from demoshape.store import repositories as repo
from demoshape.store.database import Database
from demoshape.store.models import (
    Demographics,
    Demonstration,
    Participant,
    ProtocolVersion,
    QuestionnaireResponse,
    SessionEvent,
    Study,
)
from demoshape.store.types import utc_now
from demoshape.study import planners
from demoshape.study.cache import RecordsCache, SessionRecords
from demoshape.study.counterbalance import Assignment, assign
from demoshape.study.errors import (
    InvalidInputError,
    NotFoundError,
    StaleVersionError,
    StateConflictError,
    StudyError,
)
from demoshape.study.instructions import next_instruction
from demoshape.study.protocol import Protocol
from demoshape.study.questionnaire import checked_answers, random_order
from demoshape.study.records import Throw, check_throw, classify
from demoshape.study.session import EventKind, SessionView, State, derive
from demoshape.study.snapshot import SessionSnapshot
from demoshape.study.steps import StepKind

_CODE_ALPHABET = "ABCDEFGHJKLMNPQRSTUVWXYZ23456789"


@dataclass(frozen=True)
class OrderOverride:
    """Condition and task orders chosen by the experimenter instead of counterbalancing."""

    condition_order: tuple[str, ...]
    task_order: tuple[str, ...]
    reason: str


@dataclass(frozen=True)
class DemographicsInput:
    """Optional demographics (kept in their own table)."""

    age_bracket: str | None = None
    gender: str | None = None
    coding_experience: str | None = None
    ball_throwing_experience: str | None = None


@dataclass(frozen=True)
class StudyInfo:
    """A study with its current protocol version and how many participants it enrolled."""

    study: Study
    version: ProtocolVersion
    participants: int


@dataclass(frozen=True)
class Recorded:
    """A stored demonstration and the session after it; ``replayed`` for a retried key."""

    demonstration: Demonstration
    snapshot: SessionSnapshot
    replayed: bool = False


class StudyService:
    """The study's operations over a database, a planner cache and a clock."""

    def __init__(
        self,
        database: Database,
        data_dir: Path,
        clock: Callable[[], datetime] = utc_now,
    ) -> None:
        self.database = database
        self.data_dir = data_dir
        self.planners = planners.PlannerCache(data_dir)
        self.clock = clock
        self._protocols: dict[str, Protocol] = {}
        self._protocol_by_id: dict[int, Protocol] = {}
        self._records_cache = RecordsCache()

    # -- protocols and studies -------------------------------------------------------------

    def protocol_of(self, version: ProtocolVersion) -> Protocol:
        """The parsed protocol of a stored version (parsed once per checksum)."""
        protocol = self._protocols.get(version.checksum)
        if protocol is None:
            protocol = Protocol.model_validate(version.body)
            self._protocols[version.checksum] = protocol
        return protocol

    def create_study(self, protocol: Protocol, name: str | None = None) -> StudyInfo:
        """A new study with ``protocol`` as version 1; its planner is prepared and loaded first
        (so that no submission loads it)."""
        prepared = planners.prepare(protocol, self.data_dir)
        self._planner_for(prepared)
        with self.database.writing() as session:
            now = self.clock()
            study = Study(name=name or prepared.name, created_at=now)
            session.add(study)
            session.flush()
            version = _protocol_row(study.id, 1, prepared, now)
            session.add(version)
        return StudyInfo(study, version, 0)

    def replace_protocol(self, study_id: int, protocol: Protocol) -> ProtocolVersion:
        """A new protocol version; refused once a participant is enrolled (frozen)."""
        prepared = planners.prepare(protocol, self.data_dir)
        self._planner_for(prepared)
        with self.database.writing() as session:
            self._study(session, study_id)
            if repo.participant_count(session, study_id) > 0:
                raise StateConflictError("the protocol is frozen: participants are enrolled")
            latest = repo.latest_protocol(session, study_id)
            version = 1 if latest is None else latest.version + 1
            row = _protocol_row(study_id, version, prepared, self.clock())
            session.add(row)
        return row

    def ensure_planners(self) -> list[str]:
        """Prepare (solve if missing) and load every study's planner; returns the problems.

        A study whose planner cannot be made ready is reported, not fatal: its active blocks
        answer 503 until the file is back.
        """
        with self.database.reading() as session:
            versions = [
                (v.study_id, self.protocol_of(v)) for v in repo.all_latest_protocols(session)
            ]
        problems: list[str] = []
        for study_id, protocol in versions:
            try:
                planners.prepare(protocol, self.data_dir)
                self.planners.get(protocol)
            except StudyError as exc:
                problems.append(f"study {study_id}: {exc}")
        return problems

    def study(self, study_id: int) -> StudyInfo:
        """A study, its current protocol version and its number of participants."""
        with self.database.reading() as session:
            return self._info(session, self._study(session, study_id))

    def studies(self) -> list[StudyInfo]:
        """Every study with its current protocol version."""
        with self.database.reading() as session:
            return [self._info(session, s) for s in repo.studies(session)]

    def _info(self, session: Session, study: Study) -> StudyInfo:
        return StudyInfo(
            study, self._latest(session, study.id), repo.participant_count(session, study.id)
        )

    # -- participants ----------------------------------------------------------------------

    def enrol(
        self,
        study_id: int,
        override: OrderOverride | None = None,
        demographics: DemographicsInput | None = None,
    ) -> Participant:
        """Enrol a participant with counterbalanced (or overridden, with a reason) orders."""
        with self.database.writing() as session:
            self._study(session, study_id, lock=True)
            version = self._latest(session, study_id)
            protocol = self.protocol_of(version)
            conditions: list[str] = list(protocol.conditions)
            tasks = [t.id for t in protocol.tasks]
            if override is None:
                withdrawn = repo.withdrawn_ids(session, study_id)
                existing = [
                    Assignment(tuple(p.condition_order), tuple(p.task_order))
                    for p in repo.participants(session, study_id)
                    if p.id not in withdrawn
                ]
                chosen = assign(conditions, tasks, existing)
                reason = None
            else:
                _check_override(override, conditions, tasks)
                chosen = Assignment(override.condition_order, override.task_order)
                reason = override.reason.strip()
            rng = random.Random(secrets.randbits(64))
            questionnaire = protocol.questionnaire
            participant = Participant(
                study_id=study_id,
                protocol_version_id=version.id,
                ordinal=repo.next_ordinal(session, study_id),
                code=_new_code(),
                condition_order=list(chosen.condition_order),
                task_order=list(chosen.task_order),
                questionnaire_order=random_order(questionnaire, rng) if questionnaire else [],
                questionnaire_token=secrets.token_urlsafe(24),
                override_reason=reason,
                enrolled_at=self.clock(),
                lock_version=0,
            )
            session.add(participant)
            session.flush()
            if demographics is not None:
                session.add(
                    Demographics(
                        participant_id=participant.id,
                        age_bracket=demographics.age_bracket,
                        gender=demographics.gender,
                        coding_experience=demographics.coding_experience,
                        ball_throwing_experience=demographics.ball_throwing_experience,
                    )
                )
        return participant

    def participants(self, study_id: int) -> list[SessionSnapshot]:
        """The study's participants with their sessions."""
        with self.database.reading() as session:
            self._study(session, study_id)
            return [self._cached_snapshot(session, p) for p in repo.participants(session, study_id)]

    def session(self, participant_id: int) -> SessionSnapshot:
        """The participant's session state and the instruction in effect."""
        with self.database.reading() as session:
            return self._cached_snapshot(session, self._participant(session, participant_id))

    # -- demonstrations --------------------------------------------------------------------

    def record(
        self,
        participant_id: int,
        throw: Throw,
        key: str | None = None,
        expected_version: int | None = None,
    ) -> Recorded:
        """Store a throw in the current familiarisation step or block.

        With an idempotency ``key`` already used for this participant, nothing is stored and
        the original demonstration is returned (``replayed``) if the content is the same.
        Given ``expected_version``, a session that has moved on since is refused
        (:class:`StaleVersionError`), after the replay check: a retry is not a stale write.
        """
        with self.database.writing() as session:
            records = self._records_for_write(session, participant_id)
            participant = records.participant
            if key is not None:
                earlier = next(
                    (d for d in records.demonstrations if d.idempotency_key == key), None
                )
                if earlier is not None:
                    if earlier.request_sha256 != throw.fingerprint():
                        raise InvalidInputError(
                            "Idempotency-Key", "this key was used for a different submission"
                        )
                    return Recorded(earlier, self._current(records), True)
            _check_version(participant, expected_version)
            snapshot = self._current(records)
            check_throw(snapshot.view.protocol, throw)
            demo = self._new_demonstration(snapshot, throw, key)
            repo.insert_new(session, demo)
            self._advance(session, participant)
        records.demonstrations.append(demo)
        return Recorded(demo, self._committed(records, participant))

    def correct(
        self,
        participant_id: int,
        demonstration_id: int,
        reason: str,
        throw: Throw | None,
        expected_version: int | None = None,
    ) -> Recorded:
        """Void a demonstration with a reason and, given a throw, re-enter it in its place.

        Only demonstrations of the latest step with entries can be corrected.
        """
        if not reason.strip():
            raise InvalidInputError("reason", "a correction needs a reason")
        with self.database.writing() as session:
            participant = self._participant(session, participant_id, lock=True)
            _check_version(participant, expected_version)
            snapshot = self._snapshot(session, participant)
            view = snapshot.view
            self._check_active(view)
            original = next((d for d in view.demonstrations if d.id == demonstration_id), None)
            if original is None:
                raise NotFoundError(
                    f"participant {participant_id} has no demonstration {demonstration_id}"
                )
            if original.voided_at is not None:
                raise StateConflictError("this demonstration is already voided")
            if view.records_after(original.step_index) or self._questionnaire_done_after(
                session, participant, original.step_index, view
            ):
                raise StateConflictError("later steps have entries; it can no longer be corrected")
            if throw is not None:
                check_throw(view.protocol, throw)
            now = self.clock()
            original.voided_at = now
            original.void_reason = reason.strip()
            if throw is None:
                self._bump(session, participant)
                session.flush()
                return Recorded(original, self._snapshot(session, participant))
            valid, interval = classify(view.protocol, throw.landing_distance_m)
            replacement = Demonstration(
                participant_id=participant.id,
                step_index=original.step_index,
                phase=original.phase,
                task=original.task,
                condition=original.condition,
                attempt=sum(1 for d in view.demonstrations if d.step_index == original.step_index)
                + 1,
                landing_distance_m=throw.landing_distance_m,
                valid=valid,
                interval=interval,
                robot_base_position_m=(
                    original.robot_base_position_m
                    if throw.robot_base_position_m is None
                    else throw.robot_base_position_m
                ),
                counts_before=original.counts_before,
                target_interval=original.target_interval,
                robot_to_target_m=original.robot_to_target_m,
                base_offset_m=original.base_offset_m,
                planner_name=original.planner_name,
                planner_checksum=original.planner_checksum,
                planner_belief=original.planner_belief,
                has_trajectory=throw.joints is not None,
                joints=_rows(throw.joints),
                hand_poses=_rows(throw.hand_poses),
                created_at=now,
                replaces_id=original.id,
                void_reason=None,
            )
            self._append(session, participant, replacement)
            return Recorded(replacement, self._snapshot(session, participant))

    # -- session steps ---------------------------------------------------------------------

    def end_familiarisation(
        self, participant_id: int, reason: str | None, expected_version: int | None = None
    ) -> SessionSnapshot:
        """The experimenter ends the current familiarisation step."""
        return self._append_event(
            participant_id, EventKind.FAMILIARISATION_ENDED, reason, expected_version
        )

    def pause(
        self, participant_id: int, reason: str | None, expected_version: int | None = None
    ) -> SessionSnapshot:
        """Pause the session (no throws are accepted until it resumes)."""
        return self._append_event(participant_id, EventKind.PAUSE, reason, expected_version)

    def resume(
        self, participant_id: int, reason: str | None, expected_version: int | None = None
    ) -> SessionSnapshot:
        """Resume a paused session."""
        return self._append_event(participant_id, EventKind.RESUME, reason, expected_version)

    def withdraw(
        self, participant_id: int, reason: str | None, expected_version: int | None = None
    ) -> SessionSnapshot:
        """Withdraw the participant (final; they no longer count for counterbalancing)."""
        return self._append_event(participant_id, EventKind.WITHDRAW, reason, expected_version)

    # -- questionnaire ---------------------------------------------------------------------

    def questionnaire(self, token: str) -> tuple[SessionSnapshot, QuestionnaireResponse | None]:
        """The participant behind a questionnaire link, and their answers if submitted."""
        with self.database.reading() as session:
            participant = self._by_token(session, token)
            response = repo.questionnaire_response(session, participant.id)
            return self._cached_snapshot(session, participant), response

    def submit_questionnaire(
        self, token: str, answers: Mapping[str, int]
    ) -> tuple[SessionSnapshot, QuestionnaireResponse]:
        """Store the participant's one submission (every item is required); the session after
        it, and the stored answers."""
        with self.database.writing() as session:
            participant = self._by_token(session, token, lock=True)
            records = self._records_cache.get(participant.id, participant.lock_version)
            if records is None:
                records = self._records(session, participant)
            view = self._current(records).view
            questionnaire = view.protocol.questionnaire
            if records.answered:
                raise StateConflictError("the questionnaire was already submitted")
            if questionnaire is None or view.state is not State.QUESTIONNAIRE:
                raise StateConflictError(
                    f"the session is in {view.state.value}; the questionnaire is not open"
                )
            response = QuestionnaireResponse(
                participant_id=participant.id,
                answers=checked_answers(questionnaire, answers),
                submitted_at=self.clock(),
            )
            session.add(response)
            self._advance(session, participant)
        records.answered = True
        return self._committed(records, participant), response

    # -- internals -------------------------------------------------------------------------

    def _study(self, session: Session, study_id: int, *, lock: bool = False) -> Study:
        study = repo.locked_study(session, study_id) if lock else repo.study(session, study_id)
        if study is None:
            raise NotFoundError(f"there is no study {study_id}")
        return study

    def _latest(self, session: Session, study_id: int) -> ProtocolVersion:
        version = repo.latest_protocol(session, study_id)
        if version is None:
            raise NotFoundError(f"study {study_id} has no protocol")
        return version

    def _participant(
        self, session: Session, participant_id: int, *, lock: bool = False
    ) -> Participant:
        participant = repo.participant(session, participant_id, lock=lock)
        if participant is None:
            raise NotFoundError(f"there is no participant {participant_id}")
        return participant

    def _by_token(self, session: Session, token: str, *, lock: bool = False) -> Participant:
        participant = repo.participant_by_questionnaire_token(session, token, lock=lock)
        if participant is None:
            raise NotFoundError("this questionnaire link is not valid")
        return participant

    def _planner_for(self, protocol: Protocol) -> Planner | None:
        return self.planners.get(protocol) if "active" in protocol.conditions else None

    def _records(self, session: Session, participant: Participant) -> SessionRecords:
        return SessionRecords(
            participant,
            list(repo.demonstrations(session, participant.id)),
            list(repo.events(session, participant.id)),
            repo.questionnaire_response(session, participant.id) is not None,
        )

    def _cached_snapshot(self, session: Session, participant: Participant) -> SessionSnapshot:
        """The session from the cache (records and, when timeless, the derived snapshot), or
        from the database; what was read or derived is cached."""
        records = self._records_cache.get(participant.id, participant.lock_version)
        if records is None:
            records = self._records(session, participant)
        elif records.snapshot is not None:
            return records.snapshot
        snapshot = self._derive(records.participant, records)
        records.snapshot = snapshot if snapshot.timeless else None
        self._records_cache.put(participant.id, participant.lock_version, records)
        return snapshot

    def _current(self, records: SessionRecords) -> SessionSnapshot:
        """The session derived from ``records``: the cached snapshot when they carry one."""
        if records.snapshot is not None:
            return records.snapshot
        return self._derive(records.participant, records)

    def _records_for_write(self, session: Session, participant_id: int) -> SessionRecords:
        """The participant's records for a write, its row held to the end of the transaction.

        When the cache holds the row's lock version, they come from it: one single-column read
        instead of the ORM's load of the row and the session. The cached participant is not
        in ``session``, and nothing read here is cached: the caller caches only once committed.
        """
        version = repo.locked_lock_version(session, participant_id)
        if version is None:
            raise NotFoundError(f"there is no participant {participant_id}")
        records = self._records_cache.get(participant_id, version)
        if records is None:
            return self._records(session, self._participant(session, participant_id, lock=True))
        return records

    def _snapshot(self, session: Session, participant: Participant) -> SessionSnapshot:
        return self._derive(participant, self._records(session, participant))

    def _derive(self, participant: Participant, records: SessionRecords) -> SessionSnapshot:
        protocol = self._protocol_by_id.get(participant.protocol_version_id)
        if protocol is None:
            protocol = self.protocol_of(participant.protocol)
            self._protocol_by_id[participant.protocol_version_id] = protocol
        view = derive(
            protocol,
            participant,
            records.demonstrations,
            records.events,
            records.answered,
            self.clock(),
        )
        planner = None
        if view.current is not None and view.current.step.condition == "active":
            planner = self._planner_for(protocol)
        return SessionSnapshot(participant, view, next_instruction(view, planner))

    def _check_active(self, view: SessionView) -> None:
        if view.state is State.WITHDRAWN:
            raise StateConflictError("the participant has withdrawn")
        if view.state is State.PAUSED:
            raise StateConflictError("the session is paused; resume it first")

    def _questionnaire_done_after(
        self, session: Session, participant: Participant, step_index: int, view: SessionView
    ) -> bool:
        if repo.questionnaire_response(session, participant.id) is None:
            return False
        return any(
            s.step.kind is StepKind.QUESTIONNAIRE and s.step.index > step_index for s in view.steps
        )

    def _new_demonstration(
        self, snapshot: SessionSnapshot, throw: Throw, key: str | None
    ) -> Demonstration:
        view = snapshot.view
        self._check_active(view)
        current = view.current
        if current is None or current.step.kind is StepKind.QUESTIONNAIRE:
            raise StateConflictError(f"the session is in {view.state.value}; no throws now")
        step = current.step
        instruction = snapshot.instruction
        valid, interval = classify(view.protocol, throw.landing_distance_m)
        base = instruction.base_position_m
        placed = base if throw.robot_base_position_m is None else throw.robot_base_position_m
        is_block = step.kind is StepKind.BLOCK
        return Demonstration(
            participant_id=snapshot.participant.id,
            step_index=step.index,
            phase=step.kind.value,
            task=str(step.task),
            condition=step.condition,
            attempt=current.attempts + 1,
            landing_distance_m=throw.landing_distance_m,
            valid=valid,
            interval=interval,
            robot_base_position_m=float(placed if placed is not None else 0.0),
            counts_before=list(instruction.counts) if is_block and instruction.counts else None,
            target_interval=instruction.target_interval,
            robot_to_target_m=instruction.robot_to_target_m,
            base_offset_m=instruction.base_offset_m,
            planner_name=instruction.planner_name,
            planner_checksum=instruction.planner_checksum,
            planner_belief=instruction.planner_belief,
            has_trajectory=throw.joints is not None,
            joints=_rows(throw.joints),
            hand_poses=_rows(throw.hand_poses),
            created_at=self.clock(),
            idempotency_key=key,
            request_sha256=throw.fingerprint(),
        )

    def _append(self, session: Session, participant: Participant, demo: Demonstration) -> None:
        repo.insert_new(session, demo)
        self._bump(session, participant)

    def _bump(self, session: Session, participant: Participant) -> None:
        """Advance the lock version of ``participant``, loaded in ``session``, with its row."""
        if not repo.bump_lock(session, participant):
            raise StateConflictError("the session changed at the same time; reload it")

    def _advance(self, session: Session, participant: Participant) -> None:
        """Advance the row's lock version past ``participant``'s, leaving the object as it is."""
        if not repo.advance_lock_version(session, participant.id, participant.lock_version):
            raise StateConflictError("the session changed at the same time; reload it")

    def _committed(self, records: SessionRecords, participant: Participant) -> SessionSnapshot:
        """The session after a committed write that appended to ``records`` and advanced the
        lock version of ``participant`` (as it was read); derived and cached.

        Called only once committed: a failed commit leaves the cache as it was.
        """
        records.participant = repo.with_lock_version(participant, participant.lock_version + 1)
        snapshot = self._derive(records.participant, records)
        records.snapshot = snapshot if snapshot.timeless else None
        self._records_cache.put(participant.id, records.participant.lock_version, records)
        return snapshot

    def _append_event(
        self,
        participant_id: int,
        kind: EventKind,
        reason: str | None,
        expected_version: int | None,
    ) -> SessionSnapshot:
        with self.database.writing() as session:
            records = self._records_for_write(session, participant_id)
            participant = records.participant
            _check_version(participant, expected_version)
            view = self._current(records).view
            if kind is EventKind.FAMILIARISATION_ENDED:
                if view.state is not State.FAMILIARISATION:
                    raise StateConflictError(
                        f"the session is in {view.state.value}, not familiarisation"
                    )
            elif not {
                EventKind.PAUSE: view.state not in (State.PAUSED, State.DONE, State.WITHDRAWN),
                EventKind.RESUME: view.state is State.PAUSED,
                EventKind.WITHDRAW: view.state not in (State.DONE, State.WITHDRAWN),
            }[kind]:
                raise StateConflictError(f"cannot {kind.value} a session in {view.state.value}")
            index = view.current.step.index if view.current is not None else len(view.steps)
            event = SessionEvent(
                participant_id=participant_id,
                kind=kind.value,
                step_index=index,
                reason=reason,
                created_at=self.clock(),
            )
            repo.insert_new(session, event)
            self._advance(session, participant)
        records.events.append(event)
        return self._committed(records, participant)


def _check_version(participant: Participant, expected: int | None) -> None:
    if expected is not None and participant.lock_version != expected:
        raise StaleVersionError(expected, participant.lock_version)


def _protocol_row(
    study_id: int, version: int, protocol: Protocol, now: datetime
) -> ProtocolVersion:
    return ProtocolVersion(
        study_id=study_id,
        version=version,
        body=protocol.model_dump(mode="json"),
        checksum=protocol.checksum(),
        created_at=now,
    )


def _check_override(override: OrderOverride, conditions: list[str], tasks: list[str]) -> None:
    if not override.reason.strip():
        raise InvalidInputError("override_reason", "an order override needs a reason")
    if sorted(override.condition_order) != sorted(conditions):
        raise InvalidInputError("condition_order", f"must order exactly {conditions}")
    if sorted(override.task_order) != sorted(tasks):
        raise InvalidInputError("task_order", f"must order exactly {tasks}")


def _new_code() -> str:
    return "P-" + "".join(secrets.choice(_CODE_ALPHABET) for _ in range(8))


def _rows(values: tuple[tuple[float, ...], ...] | None) -> list[list[float]] | None:
    return None if values is None else [list(row) for row in values]
