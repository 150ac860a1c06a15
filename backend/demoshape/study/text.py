"""Constraints shared by every free-text input: no U+0000, and no invisible reordering.

Text a person typed is shown to other people (the dashboard, the exports, a spreadsheet
opening a CSV). A bidirectional override or isolate (U+202A-U+202E, U+2066-U+2069) makes it
display in another order than it reads, and a zero-width character (U+200B-U+200F, U+2060,
U+FEFF) makes two different texts look the same: a reason that reads "approved" but is not,
two study names no one can tell apart. :data:`PlainText` refuses both at the API's boundary,
with one pattern the OpenAPI document states; the price is that text in a right-to-left
script cannot force its direction with these marks (it is accepted, and shown in the
browser's own bidirectional order). Rows stored before the rule may hold such characters:
a stored protocol is read with :data:`STORED`, and :func:`neutralised` shows them as visible
``<U+202E>`` in the exports, so they still load and nothing silently disappears. Passwords
are never shown, so they only refuse U+0000 (:data:`NoNul`).
"""

from __future__ import annotations

import re
from collections.abc import Callable
from typing import Any

from pydantic import GetCoreSchemaHandler, GetJsonSchemaHandler
from pydantic.json_schema import JsonSchemaValue
from pydantic_core import core_schema

HIDDEN = r"\u200b-\u200f\u202a-\u202e\u2060\u2066-\u2069\ufeff"
"""The bidirectional-control and zero-width characters, as the inside of a regex class (the
same escapes in Python and in JSON Schema's ECMA-262 dialect)."""
REFUSED = r"\x00" + HIDDEN
"""Every character :data:`PlainText` refuses, as the inside of a regex class."""
WITHOUT_NUL = r"^[^\x00]*$"
"""The JSON Schema pattern of a text without U+0000 (a password)."""
PLAIN = rf"^[^{REFUSED}]*$"
"""The JSON Schema pattern of plain text: no U+0000, no bidirectional control or zero-width
character."""
NOT_BLANK = rf"^[^{REFUSED}]*[^\s{REFUSED}][^{REFUSED}]*$"
"""The JSON Schema pattern of plain text that is not all spaces (a reason)."""
_HIDDEN = re.compile(f"[{HIDDEN}]")
STORED = {"stored": True}
"""The validation context of text read back from the database (a stored protocol): what
:data:`PlainText` refuses on input is :func:`neutralised` there instead, so old rows load."""


def _without_nul(value: str, _info: core_schema.ValidationInfo) -> str:
    # PostgreSQL's text cannot hold U+0000; refusing it everywhere keeps both databases alike.
    if "\x00" in value:
        raise ValueError("must not contain the NUL character (U+0000)")
    return value


def _plain(value: str, info: core_schema.ValidationInfo) -> str:
    hidden = _HIDDEN.search(_without_nul(value, info))
    if hidden is not None:
        if info.context is not None and info.context.get("stored"):
            return neutralised(value)
        raise ValueError(
            f"must not contain U+{ord(hidden.group()):04X}: bidirectional controls "
            "(U+202A-U+202E, U+2066-U+2069) and zero-width characters (U+200B-U+200F, "
            "U+2060, U+FEFF) would show the text other than it reads"
        )
    return value


def hidden_character(value: str) -> str | None:
    """The first bidirectional-control or zero-width character of ``value``, if any."""
    found = _HIDDEN.search(value)
    return None if found is None else found.group()


def neutralised(value: str) -> str:
    """``value`` with each bidirectional-control or zero-width character written as visible
    ``<U+XXXX>`` (for text stored before :data:`PlainText` refused them)."""
    return _HIDDEN.sub(lambda found: f"<U+{ord(found.group()):04X}>", value)


def neutralised_json(value: Any) -> Any:
    """A JSON value with every string in it :func:`neutralised` (keys included)."""
    if isinstance(value, str):
        return neutralised(value)
    if isinstance(value, dict):
        return {neutralised_json(key): neutralised_json(item) for key, item in value.items()}
    if isinstance(value, list):
        return [neutralised_json(item) for item in value]
    return value


class _Refusing:
    """The check after a text's own, and its pattern in the JSON Schema (unless the text has
    a pattern of its own, which then excludes the same characters itself)."""

    def __init__(
        self, check: Callable[[str, core_schema.ValidationInfo], str], pattern: str
    ) -> None:
        self._check = check
        self._pattern = pattern

    def __get_pydantic_core_schema__(
        self, source: Any, handler: GetCoreSchemaHandler
    ) -> core_schema.CoreSchema:
        return core_schema.with_info_after_validator_function(self._check, handler(source))

    def __get_pydantic_json_schema__(
        self, schema: core_schema.CoreSchema, handler: GetJsonSchemaHandler
    ) -> JsonSchemaValue:
        json_schema = handler(schema)
        json_schema.setdefault("pattern", self._pattern)
        return json_schema


PlainText = _Refusing(_plain, PLAIN)
"""Refuse text holding U+0000, a bidirectional control or a zero-width character: a field
error naming the character, rather than a database error or a misleading display."""
NoNul = _Refusing(_without_nul, WITHOUT_NUL)
"""Refuse text holding U+0000 only (a password, which is never shown)."""
