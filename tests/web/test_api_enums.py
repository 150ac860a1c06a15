"""The API's enums are the domain's: each field of one lists exactly the enum's values where it
is in the OpenAPI document (no component of its own), reads its member and refuses the rest."""

from __future__ import annotations

from enum import StrEnum
from typing import Annotated, Any, get_args

import pytest
from pydantic import BaseModel, ValidationError

from demoshape.robot.adapter import RobotState
from demoshape.services.refused_entries import DISMISSED, RE_ENTERED
from demoshape.station.orders import Recording
from demoshape.study.records import MovedBy, RecordingLost
from demoshape.web.json_types import inline_enum
from demoshape.web.openapi_document import document

FIELDS: tuple[tuple[str, str, tuple[str, ...]], ...] = (
    ("DemonstrationOut", "robot_moved_by", tuple(MovedBy)),
    ("DemonstrationOut", "recording_lost", tuple(RecordingLost)),
    ("SubmissionIn", "robot_moved_by", (MovedBy.MANUAL,)),
    ("StationRobotOut", "state", tuple(RobotState)),
    ("RobotOut", "recording", get_args(Recording)),
    ("RefusedEntryOut", "resolution", (RE_ENTERED, DISMISSED)),
)


def _values(schema: dict[str, Any]) -> list[str]:
    """The values a property's schema lists (``const``: one), its null alternative aside."""
    for option in schema.get("anyOf", [schema]):
        if "enum" in option:
            return list(option["enum"])
        if "const" in option:
            return [option["const"]]
    raise AssertionError(f"no values in {schema}")


@pytest.mark.parametrize(("component", "name", "values"), FIELDS)
def test_the_document_lists_the_domains_values_where_the_field_is(
    component: str, name: str, values: tuple[str, ...]
) -> None:
    schemas = document()["components"]["schemas"]
    assert _values(schemas[component]["properties"][name]) == [str(v) for v in values]


def test_no_enum_is_a_component_of_its_own() -> None:
    schemas = document()["components"]["schemas"]
    assert not {"MovedBy", "RecordingLost", "RobotState"} & set(schemas)


class _Colour(StrEnum):
    RED = "red"
    GREEN = "green"


class _Body(BaseModel):
    colour: Annotated[str, inline_enum(_Colour)]
    only_red: Annotated[str, inline_enum(_Colour, _Colour.RED)] | None = None


def test_a_value_reads_as_its_member_and_answers_as_its_value() -> None:
    body = _Body.model_validate_json('{"colour": "green", "only_red": "red"}')
    assert body.colour is _Colour.GREEN and body.only_red is _Colour.RED
    assert body.model_dump_json() == '{"colour":"green","only_red":"red"}'


@pytest.mark.parametrize("given", [{"colour": "blue"}, {"colour": "red", "only_red": "green"}])
def test_another_value_is_refused_naming_the_values(given: dict[str, str]) -> None:
    with pytest.raises(ValidationError) as refused:
        _Body.model_validate(given)
    (error,) = refused.value.errors()
    assert error["type"] == "literal_error"
    assert "'red'" in error["msg"] and "_Colour" not in error["msg"]
