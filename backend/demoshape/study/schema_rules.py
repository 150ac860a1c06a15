"""A model validator's rule, said again in JSON Schema, so that the OpenAPI document states it.

Pydantic writes a field's own constraints (ranges, lengths, patterns) into the document, but a
rule over several fields lives in a validator it cannot read: "exactly one of these", "these
together or none", "this field exactly when that one has this value". Each function below
gives the JSON Schema of one such rule, for a model's ``json_schema_extra``: a field "given" is
present and not null (its own schema says the rest), "absent" is left out or null. Each rule
sits in an ``allOf`` of its own, so that rules add up and a generated TypeScript type
intersects them with the model's fields. The validator stays the server's check (its message
names the rule), the schema is what a client reads; the price is that the rule is written
twice, so the tests check that both agree.
"""

from __future__ import annotations

from collections.abc import Iterable
from typing import Any

JsonSchema = dict[str, Any]
_NOT_NULL: JsonSchema = {"not": {"type": "null"}}


def _given(names: Iterable[str]) -> JsonSchema:
    chosen = sorted(names)
    return {"required": chosen, "properties": dict.fromkeys(chosen, _NOT_NULL)}


def _absent(names: Iterable[str]) -> JsonSchema:
    return {"properties": {name: {"type": "null"} for name in sorted(names)}}


def _rule(schema: JsonSchema) -> JsonSchema:
    return {"allOf": [schema]}


def exactly_one(*names: str) -> JsonSchema:
    """Exactly one of the fields ``names`` is given."""
    return _rule({"oneOf": [_given([name]) for name in names]})


def at_least_one(*names: str) -> JsonSchema:
    """At least one of the fields ``names`` is given."""
    return _rule({"anyOf": [_given([name]) for name in names]})


def together_or_none(names: tuple[str, ...], needing: tuple[str, ...] = ()) -> JsonSchema:
    """The fields ``names`` are all given or none is, and then neither are the fields
    ``needing`` them."""
    return _rule({"anyOf": [_given(names), _absent([*names, *needing])]})


def exactly_when(field: str, value: str, others: list[str], given: str) -> JsonSchema:
    """``given`` is given exactly when ``field`` is ``value`` (else one of ``others``)."""
    with_it = _given([given])
    with_it["properties"][field] = {"const": value}
    without = _absent([given])
    without["properties"][field] = {"enum": others}
    return _rule({"oneOf": [with_it, without]})
