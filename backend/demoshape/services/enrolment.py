"""Enrolment: a new participant with counterbalanced (or overridden) orders and a code.

Withdrawn participants do not count for the counterbalancing; erased ones are deleted
(:mod:`.erasure`), so they do not either, and their id and ordinal are not given again.
"""

from __future__ import annotations

import random
import secrets
from dataclasses import asdict, dataclass

from demoshape.services.context import ServiceContext
from demoshape.services.erasure import next_participant_id
from demoshape.services.lookups import find_study, latest_protocol
from demoshape.store import repositories as repo
from demoshape.store.models import Demographics, Participant
from demoshape.study.counterbalance import Assignment, assign
from demoshape.study.errors import InvalidInputError, StateConflictError
from demoshape.study.questionnaire import random_order
from demoshape.study.shapes import ParticipantRecord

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


def enrol(
    context: ServiceContext,
    study_id: int,
    override: OrderOverride | None = None,
    demographics: DemographicsInput | None = None,
) -> ParticipantRecord:
    """Enrol a participant with counterbalanced (or overridden, with a reason) orders.

    The study's row is held while the orders are chosen, so enrolments from several stations
    at once each see the ones before them and the counterbalancing stays exact.
    """
    with context.database.writing() as session:
        if find_study(session, study_id, lock=True).archived_at is not None:
            raise StateConflictError(
                f"study {study_id} is archived: unarchive it to enrol participants"
            )
        version = latest_protocol(session, study_id)
        protocol = context.protocol_of(version)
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
            id=next_participant_id(context, session),
            study_id=study_id,
            protocol_version_id=version.id,
            ordinal=repo.next_ordinal(session, study_id),
            code=_new_code(),
            condition_order=list(chosen.condition_order),
            task_order=list(chosen.task_order),
            questionnaire_order=random_order(questionnaire, rng) if questionnaire else [],
            questionnaire_token=secrets.token_urlsafe(24),
            override_reason=reason,
            enrolled_at=context.clock(),
            lock_version=0,
        )
        session.add(participant)
        session.flush()
        if demographics is not None:
            session.add(Demographics(participant_id=participant.id, **asdict(demographics)))
    return participant


def _check_override(override: OrderOverride, conditions: list[str], tasks: list[str]) -> None:
    if not override.reason.strip():
        raise InvalidInputError("override_reason", "an order override needs a reason")
    if sorted(override.condition_order) != sorted(conditions):
        raise InvalidInputError("condition_order", f"must order exactly {conditions}")
    if sorted(override.task_order) != sorted(tasks):
        raise InvalidInputError("task_order", f"must order exactly {tasks}")


def _new_code() -> str:
    return "P-" + "".join(secrets.choice(_CODE_ALPHABET) for _ in range(8))
