"""Behaviour the application relies on, on SQLite and on PostgreSQL alike."""

from __future__ import annotations

import threading
from datetime import UTC, datetime

from alembic import command
from sqlalchemy import inspect, select
from sqlalchemy.orm import Session

from demoshape.store import repositories as repo
from demoshape.store.database import Database
from demoshape.store.migrate import alembic_config, is_at_head, upgrade
from demoshape.store.models import Demonstration, Participant, ProtocolVersion, Study

NOW = datetime(2026, 5, 4, 9, 0, tzinfo=UTC)


def _participant(database: Database) -> int:
    with database.writing() as session:
        study = Study(name="s", created_at=NOW)
        session.add(study)
        session.flush()
        version = ProtocolVersion(
            study_id=study.id, version=1, body={"a": [1, 2.5]}, checksum="0" * 64, created_at=NOW
        )
        session.add(version)
        session.flush()
        participant = Participant(
            study_id=study.id,
            protocol_version_id=version.id,
            ordinal=1,
            code="P001",
            condition_order=["natural", "active"],
            task_order=["forward", "backward"],
            questionnaire_order=[],
            questionnaire_token="t" * 32,
            override_reason=None,
            enrolled_at=NOW,
            lock_version=0,
        )
        session.add(participant)
        session.flush()
        return participant.id


def test_the_migrations_go_down_to_nothing_and_up_again(database_url: str) -> None:
    command.downgrade(alembic_config(database_url), "base")
    database = Database(database_url)
    with database.read_engine.connect() as connection:
        assert inspect(connection).get_table_names() == ["alembic_version"]
    database.dispose()
    assert not is_at_head(database_url)
    upgrade(database_url)
    assert is_at_head(database_url)


def test_json_booleans_and_nulls_round_trip(database_url: str) -> None:
    database = Database(database_url)
    pid = _participant(database)
    belief = {"mu": -0.125, "sigma": 0.5, "n": 3}
    with database.writing() as session:
        session.add(
            Demonstration(
                participant_id=pid,
                step_index=0,
                phase="block",
                task="forward",
                condition="active",
                attempt=1,
                landing_distance_m=0.75,
                valid=True,
                robot_base_position_m=-0.25,
                counts_before=[0, 1, None],
                planner_belief=belief,
                has_trajectory=False,
                joints=None,
                created_at=NOW,
                idempotency_key="throw-0",
            )
        )
    with database.reading() as session:
        stored = repo.demonstrations(session, pid)[0]
        assert stored.valid is True and stored.has_trajectory is False
        assert stored.counts_before == [0, 1, None]
        assert stored.planner_belief == belief
        assert stored.joints is None and stored.voided_at is None
        participant = repo.participant(session, pid)
        assert participant is not None
        assert participant.condition_order == ["natural", "active"]
        version = session.scalars(select(ProtocolVersion)).one()
        assert version.body == {"a": [1, 2.5]}
    database.dispose()


def test_a_stale_lock_version_is_a_conflict(database_url: str) -> None:
    database = Database(database_url)
    pid = _participant(database)
    with database.reading() as session:
        stale = repo.participant(session, pid)
    assert stale is not None
    with database.writing() as session:
        assert repo.locked_lock_version(session, pid) == 0
        assert repo.advance_lock_version(session, pid, 0)
        assert repo.locked_lock_version(session, pid) == 1
    with database.writing() as session:
        assert not repo.advance_lock_version(session, pid, stale.lock_version)
    with database.reading() as session:
        assert session.scalar(select(Participant.lock_version)) == 1
    database.dispose()


def test_overlapping_bumps_never_lose_one(database_url: str, database_backend: str) -> None:
    """Two write transactions bump the same participant; the count of successes is kept.

    PostgreSQL lets the second read the old version, blocks its UPDATE on the first's row lock
    and, READ COMMITTED, finds no row left to update: a conflict. SQLite makes the second wait
    at BEGIN, so it reads the first's version and its bump succeeds.
    """
    database = Database(database_url)
    pid = _participant(database)
    started = threading.Event()
    outcome: list[bool] = []

    def second() -> None:
        with Session(database.write_engine) as session, session.begin():
            started.set()
            record = session.get(Participant, pid)
            assert record is not None
            outcome.append(repo.advance_lock_version(session, pid, record.lock_version))

    with Session(database.write_engine) as session, session.begin():
        record = session.get(Participant, pid)
        assert record is not None and repo.advance_lock_version(session, pid, record.lock_version)
        thread = threading.Thread(target=second)
        thread.start()
        started.wait(timeout=10)
        thread.join(timeout=0.3)  # the second is blocked until this transaction ends
        assert thread.is_alive()
    thread.join(timeout=20)
    assert not thread.is_alive() and len(outcome) == 1
    with database.reading() as session:
        final = repo.participant(session, pid)
        assert final is not None and final.lock_version == 1 + outcome[0]
    if database_backend == "postgresql":
        assert outcome == [False]
    database.dispose()
