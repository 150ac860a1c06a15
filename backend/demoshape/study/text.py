"""Constraints shared by every free-text input."""

from __future__ import annotations

from typing import Any

from pydantic import GetCoreSchemaHandler, GetJsonSchemaHandler
from pydantic.json_schema import JsonSchemaValue
from pydantic_core import core_schema

WITHOUT_NUL = r"^[^\x00]*$"
"""The JSON Schema pattern of a text without U+0000."""
NOT_BLANK = r"^[^\x00]*[^\s\x00][^\x00]*$"
"""The JSON Schema pattern of a text without U+0000 that is not all spaces (a reason)."""


def _without_nul(value: str) -> str:
    # PostgreSQL's text cannot hold U+0000; refusing it everywhere keeps both databases alike.
    if "\x00" in value:
        raise ValueError("must not contain the NUL character (U+0000)")
    return value


class _NoNul:
    """The check after a text's own, and its pattern in the JSON Schema (unless the text has
    a pattern of its own, which then excludes U+0000 itself)."""

    def __get_pydantic_core_schema__(
        self, source: Any, handler: GetCoreSchemaHandler
    ) -> core_schema.CoreSchema:
        return core_schema.no_info_after_validator_function(_without_nul, handler(source))

    def __get_pydantic_json_schema__(
        self, schema: core_schema.CoreSchema, handler: GetJsonSchemaHandler
    ) -> JsonSchemaValue:
        json_schema = handler(schema)
        json_schema.setdefault("pattern", WITHOUT_NUL)
        return json_schema


NoNul = _NoNul()
"""Refuse text holding U+0000: a field error rather than a database error."""
