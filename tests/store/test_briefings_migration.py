"""Migration 0007 on SQLite and PostgreSQL: a protocol stored before briefings existed comes
back with the same body and checksum, and the new tables start empty."""

from __future__ import annotations

from datetime import UTC, datetime

from alembic import command
from sqlalchemy import func, select

from demoshape.store.database import Database
from demoshape.store.migrate import alembic_config, upgrade
from demoshape.store.models import BriefingShown, ProtocolVersion, QuestionnaireExclusion, Study
from demoshape.study.protocol import Protocol
from support.briefings import STORED_CHECKSUM, stored_body


def test_a_stored_protocol_keeps_its_checksum_after_0007(empty_database_url: str) -> None:
    command.upgrade(alembic_config(empty_database_url), "0006")  # the schema before 0007
    body = stored_body()
    now = datetime(2026, 1, 1, tzinfo=UTC)
    database = Database(empty_database_url)
    with database.writing() as session:
        study = Study(name="before briefings", created_at=now)
        session.add(study)
        session.flush()
        session.add(
            ProtocolVersion(
                study_id=study.id, version=1, body=body, checksum=STORED_CHECKSUM, created_at=now
            )
        )
    database.dispose()
    upgrade(empty_database_url)
    database = Database(empty_database_url)
    with database.reading() as session:
        stored = session.scalars(select(ProtocolVersion)).one()
        notes = [
            session.scalar(select(func.count()).select_from(model))
            for model in (BriefingShown, QuestionnaireExclusion)
        ]
        kept_body, kept_checksum = stored.body, stored.checksum
    database.dispose()
    assert kept_body == body
    protocol = Protocol.model_validate(kept_body)
    assert protocol.checksum() == kept_checksum == STORED_CHECKSUM
    assert protocol.briefing("active") is None
    assert notes == [0, 0]
