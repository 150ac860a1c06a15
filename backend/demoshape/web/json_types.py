"""Numbers and enums read as the OpenAPI document states them.

JSON Schema counts ``3.0`` as an integer, so a client (or a fuzzer reading the document) may
send it where the document says ``integer``: :data:`Whole`, after a strict integer's own
constraints (``Annotated[int, Field(strict=True, ge=0), Whole]``), takes it as ``3`` and still
refuses what strictness is for, a string, a boolean or a fraction. A field of a domain's enum
is stated where it is, as the enum's values (:func:`inline_enum`).
"""

from __future__ import annotations

from enum import StrEnum
from typing import Any, Literal, cast

from pydantic import BeforeValidator, GetCoreSchemaHandler, GetPydanticSchema
from pydantic_core import core_schema


def _whole(value: object) -> object:
    if isinstance(value, float) and value.is_integer():
        return int(value)
    return value


Whole = BeforeValidator(_whole)
"""A strict integer also takes a float with no fraction (``3.0`` is ``3``); placed last, so
that the integer's constraints stay in its JSON Schema."""


def inline_enum(enum: type[StrEnum], *members: StrEnum) -> GetPydanticSchema:
    """Pydantic metadata for ``Annotated[str, inline_enum(enum)]``: one of the values of a
    domain's enum (or of only ``members`` of it), read as its member and listed in the document
    where the field is (``{"type": "string", "enum": [...]}``, as a ``Literal`` of the values
    would be) rather than as a component of its own, so that the domain's enum is the API's
    without being typed again (``Annotated[enum, ...]`` would add the component)."""
    values = tuple(member.value for member in (members or tuple(enum)))
    literal = cast(Any, Literal)[values]

    def schema(_source: Any, handler: GetCoreSchemaHandler) -> core_schema.CoreSchema:
        return core_schema.no_info_after_validator_function(enum, handler(literal))

    return GetPydanticSchema(schema)
