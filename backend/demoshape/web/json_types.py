"""Numbers read as the OpenAPI document states them.

JSON Schema counts ``3.0`` as an integer, so a client (or a fuzzer reading the document) may
send it where the document says ``integer``: :data:`Whole`, after a strict integer's own
constraints (``Annotated[int, Field(strict=True, ge=0), Whole]``), takes it as ``3`` and still
refuses what strictness is for, a string, a boolean or a fraction.
"""

from __future__ import annotations

from pydantic import BeforeValidator


def _whole(value: object) -> object:
    if isinstance(value, float) and value.is_integer():
        return int(value)
    return value


Whole = BeforeValidator(_whole)
"""A strict integer also takes a float with no fraction (``3.0`` is ``3``); placed last, so
that the integer's constraints stay in its JSON Schema."""
