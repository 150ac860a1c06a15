"""The OpenAPI document states the rules the server enforces: what the document calls valid, the
server accepts, and what it refuses, the server refuses, for each rule a validator keeps over
several fields (exactly one of, together or none, this field exactly when), each pattern written
beside a check (a study's name, a robot's address, a reason, text without U+0000), and the
numbers JSON Schema calls integers (``3.0``). A parameter is never null, only absent.

Each rule is checked both ways on the document's own schema (``jsonschema``, with its
references) against the model's validation (pydantic), over every combination of its fields.
"""

from __future__ import annotations

import itertools
import re
from collections.abc import Callable, Iterator
from typing import Any

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from jsonschema import Draft202012Validator
from pydantic import BaseModel, ValidationError
from referencing import Registry, Resource
from referencing.jsonschema import DRAFT202012

from demoshape.station.attachment import ADDRESS_PATTERN, checked_url
from demoshape.study.errors import InvalidInputError
from demoshape.study.protocol import Protocol, paper_ballthrow, paper_ballthrow_2d
from demoshape.study.protocol_parts import Geometry, PlannerSpec, Target
from demoshape.web.openapi_document import document
from demoshape.web.schemas import CorrectionIn, ParticipantIn, QuestionnaireIn
from demoshape.web.study_schemas import NAME_PATTERN, ProtocolIn, StudyIn, StudyPatchIn

DOCUMENT = document()
_REGISTRY = Registry().with_resource(
    "urn:doc", Resource.from_contents(DOCUMENT, default_specification=DRAFT202012)
)
_VALUES = {"given", "null", "absent"}


def _documented(model: type[BaseModel]) -> Callable[[dict[str, Any]], bool]:
    """Whether the document's schema of ``model`` calls a body valid."""
    schema = {"$ref": f"urn:doc#/components/schemas/{model.__name__}"}
    validator = Draft202012Validator(schema, registry=_REGISTRY)
    return validator.is_valid


def _accepted(model: type[BaseModel], body: dict[str, Any]) -> bool:
    try:
        model.model_validate(body)
    except ValidationError:
        return False
    return True


def _combinations(base: dict[str, Any], values: dict[str, Any]) -> Iterator[dict[str, Any]]:
    """``base`` with each of ``values``' fields given, null or left out, in every combination."""
    names = sorted(values)
    for choice in itertools.product(sorted(_VALUES), repeat=len(names)):
        body = dict(base)
        for name, how in zip(names, choice, strict=True):
            if how == "given":
                body[name] = values[name]
            elif how == "null":
                body[name] = None
        yield body


PAPER = paper_ballthrow().model_dump(mode="json")
RULES: list[tuple[type[BaseModel], dict[str, Any], dict[str, Any]]] = [
    (StudyIn, {}, {"preset": "paper-ballthrow", "protocol": PAPER}),
    (ProtocolIn, {}, {"preset": "paper-ballthrow-adaptive", "protocol": PAPER}),
    (StudyPatchIn, {}, {"name": "A study", "archived": True}),
    (
        ParticipantIn,
        {},
        {
            "condition_order": ["active", "natural"],
            "task_order": ["forward", "backward"],
            "override_reason": "pilot order",
        },
    ),
    (Target, {"kind": "counts"}, {"counts": [2, 2, 2, 2, 2, 2]}),
    (Target, {"kind": "uniform"}, {"counts": [2, 2, 2, 2, 2, 2]}),
    (PlannerSpec, {"kind": "ppo"}, {"model_path": "m.zip"}),
    (PlannerSpec, {"kind": "exact"}, {"model_path": "m.zip"}),
    (
        Geometry,
        {"target_area_distance": 0.9, "travel_min": -0.5, "travel_max": 0.5},
        {"travel_min_y": -0.5, "travel_max_y": 0.5, "natural_base_y": 0.0},
    ),
]


@pytest.mark.parametrize(("model", "base", "values"), RULES)
def test_a_rule_over_several_fields_is_the_documents_as_the_validators(
    model: type[BaseModel], base: dict[str, Any], values: dict[str, Any]
) -> None:
    documented = _documented(model)
    for body in _combinations(base, values):
        assert documented(body) == _accepted(model, body), body


def test_over_two_features_the_document_asks_for_the_y_limits_and_no_adaptive_planner() -> None:
    documented = _documented(Protocol)
    two = paper_ballthrow_2d().model_dump(mode="json")
    assert documented(two) and _accepted(Protocol, two)
    without_y = two | {"geometry": {k: v for k, v in two["geometry"].items() if "_y" not in k}}
    adaptive = two | {"planner": {"kind": "adaptive"}}
    for body in (without_y, adaptive):
        assert not documented(body) and not _accepted(Protocol, body)


def _name_accepted(name: str) -> bool:
    return _accepted(StudyPatchIn, {"name": name})


@settings(max_examples=400, deadline=None, suppress_health_check=list(HealthCheck))
@given(st.text(alphabet=st.sampled_from(["0", "7", " ", "\t", "\u3000", "a", "\x00", "٣"])))
def test_the_name_pattern_is_what_a_name_may_be(name: str) -> None:
    matches = re.search(NAME_PATTERN, name) is not None and 1 <= len(name) <= 200
    assert matches == _name_accepted(name), repr(name)


def _address_accepted(url: str) -> bool:
    try:
        checked_url(url)
    except InvalidInputError:
        return False
    return True


@settings(max_examples=300, deadline=None, suppress_health_check=list(HealthCheck))
@given(st.from_regex(ADDRESS_PATTERN, fullmatch=True))
def test_every_address_the_pattern_allows_attaches(url: str) -> None:
    assert _address_accepted(url), url


@pytest.mark.parametrize(
    "url",
    [
        "tcp://[::1]:9559",
        "tcps://[fe80::1:2]:9503",
        "TCP://pepper.local:9559/",
        " tcp://192.0.2.10:09559 ",
        "tcp://[1:2:3:4:5:6:7:8]:1",
        "tcp://[0]:1",
        "tcp://[::ffff:192.0.2.1]:9559",
        "tcp://host:0",
        "tcp://host:65536",
        "tcp://user@host:9559",
        "tcp://host:9559/path",
        "http://host:9559",
    ],
)
def test_the_address_pattern_and_the_check_agree(url: str) -> None:
    assert (re.search(ADDRESS_PATTERN, url) is not None) == _address_accepted(url), url


@pytest.mark.parametrize("reason", ["", " ", "\t \n", "x\x00"])
def test_a_blank_reason_is_refused_by_the_document_too(reason: str) -> None:
    documented = _documented(CorrectionIn)
    assert not documented({"reason": reason})
    assert documented({"reason": " lost the tape "})


def test_text_without_nul_and_answers_keyed_by_item_are_documented() -> None:
    documented = _documented(QuestionnaireIn)
    assert documented({"answers": {"landing_distance_diversity": 5}})
    assert not documented({"answers": {"Not an item": 5}})
    assert not documented({"answers": {"item": 11}})
    assert not _documented(StudyPatchIn)({"name": "with\x00nul"})
    assert _accepted(QuestionnaireIn, {"answers": {"item": 5.0}})
    for refused in ("5", True, 5.5):
        assert not _accepted(QuestionnaireIn, {"answers": {"item": refused}})


def test_no_parameter_is_documented_as_null() -> None:
    for path, operations in DOCUMENT["paths"].items():
        for method, operation in operations.items():
            for parameter in operation.get("parameters", []):
                schema = parameter["schema"]
                kinds = [o.get("type") for o in schema.get("anyOf", [schema])]
                assert "null" not in kinds, (method, path, parameter["name"])
