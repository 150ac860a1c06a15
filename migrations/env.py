"""Alembic environment: runs the migrations online against ``sqlalchemy.url``."""

from __future__ import annotations

from alembic import context

from demoshape.store.database import make_engine
from demoshape.store.models import Base

config = context.config
url = config.get_main_option("sqlalchemy.url")
if not url:
    raise RuntimeError("set sqlalchemy.url (demoshape.store.migrate does it from DATABASE_URL)")

engine = make_engine(url, for_writes=True)
try:
    with engine.connect() as connection:
        context.configure(
            connection=connection,
            target_metadata=Base.metadata,
            render_as_batch=connection.dialect.name == "sqlite",
        )
        with context.begin_transaction():
            context.run_migrations()
finally:
    engine.dispose()
