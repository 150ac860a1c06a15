"""Counting the SQL statements a service context's read engine runs (tests, benchmarks)."""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager
from typing import Any

from sqlalchemy import event

from demoshape.services.context import ServiceContext


@contextmanager
def counted(context: ServiceContext) -> Iterator[list[str]]:
    """The statements the context's read engine runs inside the block."""
    statements: list[str] = []

    def on_execute(*args: Any) -> None:
        statements.append(args[2])

    engine = context.database.read_engine
    event.listen(engine, "before_cursor_execute", on_execute)
    try:
        yield statements
    finally:
        event.remove(engine, "before_cursor_execute", on_execute)
