"""A throw's typed fields are declared once (``study.records.Measurement``): every layer that
holds them declares each with its type, and the layers pass them on by name.

The declarations the conversions cannot derive (the API's bodies and answers, the store's
columns, the domain's record shapes, the client's bodies, the exports) are checked against
the one declaration here, so a field added there and forgotten in one of them fails here,
naming the layer.
"""

from __future__ import annotations

import types
import typing
from dataclasses import fields
from datetime import UTC, datetime
from typing import Any

import pytest
from pydantic import BaseModel
from sqlalchemy import Float

from demoshape.client.bodies import Demonstration as DemonstrationBody
from demoshape.services.export_rows import demonstration_json, refused_json
from demoshape.services.exports import CSV_COLUMNS
from demoshape.services.refused_entries import Refusal, refusal_row
from demoshape.store.models import Base, Demonstration, RefusedEntry
from demoshape.store.rows import demonstration_row
from demoshape.study.entries import Entry, InstructionGiven
from demoshape.study.records import MEASURED, Measurement, Throw, measured
from demoshape.study.shapes import DemonstrationRecord, RefusedEntryRecord
from demoshape.study.steps import Step, StepKind
from demoshape.web.convert import demonstration_out
from demoshape.web.export_schemas import ExportedDemonstrationOut, ExportedRefusedEntryOut
from demoshape.web.routes.participants import _throw
from demoshape.web.routes.refused_entries import (
    RefusedEntryIn,
    RefusedEntryOut,
    refused_entry_out,
)
from demoshape.web.schemas import DemonstrationIn, DemonstrationOut

DECLARED = {f.name: f.type for f in fields(Measurement)}
MODELS: tuple[type[BaseModel], ...] = (
    DemonstrationIn,
    DemonstrationOut,
    RefusedEntryIn,
    RefusedEntryOut,
    ExportedDemonstrationOut,
    ExportedRefusedEntryOut,
)
RECORDS = (DemonstrationRecord, RefusedEntryRecord)
TABLES: tuple[type[Base], ...] = (Demonstration, RefusedEntry)


def _types(annotation: Any) -> set[Any]:
    """The plain types an annotation allows (``Annotated`` and unions unwrapped)."""
    if typing.get_origin(annotation) is typing.Annotated:
        return _types(typing.get_args(annotation)[0])
    if isinstance(annotation, types.UnionType) or typing.get_origin(annotation) is typing.Union:
        return set().union(*(_types(arg) for arg in typing.get_args(annotation)))
    return {annotation}


def _domain_types(name: str) -> set[Any]:
    return _types(typing.get_type_hints(Measurement)[name])


def test_the_declaration_is_the_throws_first_fields() -> None:
    assert tuple(DECLARED) == MEASURED
    assert tuple(f.name for f in fields(Throw))[: len(MEASURED)] == MEASURED


@pytest.mark.parametrize("model", MODELS, ids=lambda m: m.__name__)
@pytest.mark.parametrize("name", MEASURED)
def test_each_api_body_declares_it_with_its_type(model: type[BaseModel], name: str) -> None:
    assert name in model.model_fields, f"{model.__name__} lacks {name}"
    allowed = _types(model.model_fields[name].annotation)
    # An answer may promise more than the domain (a stored position is never null).
    assert float in allowed and allowed <= _domain_types(name), (model.__name__, allowed)


@pytest.mark.parametrize("table", TABLES, ids=lambda t: t.__name__)
@pytest.mark.parametrize("name", MEASURED)
def test_each_table_has_its_column(table: type[Base], name: str) -> None:
    columns = table.__table__.columns
    assert name in columns, f"{table.__tablename__} lacks the column {name}"
    assert isinstance(columns[name].type, Float)
    hints = _types(typing.get_type_hints(table)[name].__args__[0])
    assert float in hints and hints <= _domain_types(name)


@pytest.mark.parametrize("record", RECORDS, ids=lambda r: r.__name__)
@pytest.mark.parametrize("name", MEASURED)
def test_each_record_shape_reads_it(record: type, name: str) -> None:
    hints = typing.get_type_hints(record)
    assert name in hints, f"{record.__name__} lacks {name}"
    assert float in _types(hints[name]) and _types(hints[name]) <= _domain_types(name)


@pytest.mark.parametrize("name", MEASURED)
def test_the_client_sends_it(name: str) -> None:
    assert name in typing.get_type_hints(DemonstrationBody)


@pytest.mark.parametrize("name", MEASURED)
def test_the_exports_carry_it(name: str) -> None:
    assert name in CSV_COLUMNS
    at = datetime(2026, 1, 1, tzinfo=UTC)
    assert name in demonstration_json(Demonstration(created_at=at))
    assert name in refused_json(RefusedEntry(typed_at=at, created_at=at))


def _distinct() -> dict[str, float]:
    """A value of its own for each field, so that a field passed on as another shows."""
    return {name: 0.25 + 0.125 * i for i, name in enumerate(MEASURED)}


def test_a_throw_reaches_its_row_and_its_answer_field_for_field() -> None:
    values = _distinct()
    throw = _throw(DemonstrationIn.model_validate(values))
    assert measured(throw) == values
    entry = Entry(
        step=Step(index=1, kind=StepKind.BLOCK, task="forward", condition="active"),
        attempt=1,
        throw=throw,
        valid=True,
        interval=0,
        robot_base_position_m=values["robot_base_position_m"],
        robot_base_position_y_m=values["robot_base_position_y_m"],
        decision=InstructionGiven(),
    )
    row = demonstration_row(1, entry, datetime(2026, 1, 1, tzinfo=UTC))
    assert measured(row) == values
    row.id, row.voided_at, row.void_reason, row.replaces_id = 1, None, None, None
    assert measured(demonstration_out(row)) == values


def test_a_refused_entry_keeps_each_field() -> None:
    values = _distinct()
    body = RefusedEntryIn.model_validate(
        values
        | {
            "key": "k",
            "instruction": {"state": "block"},
            "station": "A",
            "status": 412,
            "reason": "the session changed",
            "typed_at": "2026-12-16T10:00:00Z",
        }
    )
    refusal = Refusal(
        **measured(body),
        key=body.key,
        instruction=body.instruction.stored(),
        station=body.station,
        status=body.status,
        reason=body.reason,
        typed_at=body.typed_at,
    )
    row = refusal_row(1, refusal, datetime(2026, 1, 1, tzinfo=UTC))
    assert measured(row) == values
    row.id, row.closed_at, row.resolution = 1, None, None
    row.dismiss_reason, row.demonstration_id = None, None
    assert measured(refused_entry_out(row)) == values
