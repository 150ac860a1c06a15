"""The protocol's briefings: validated, and absent from the canonical JSON when unset, so a
protocol stored before they existed keeps its checksum."""

from __future__ import annotations

import json
from typing import Any

import pytest
from pydantic import ValidationError

from demoshape.study.protocol import MAX_BRIEFING, PAPER_ACTIVE_BRIEFING, Protocol, paper_ballthrow
from support.briefings import STORED_CHECKSUM, stored_body


def test_a_stored_protocol_without_briefings_keeps_its_canonical_json_and_checksum() -> None:
    stored = stored_body()
    protocol = Protocol.model_validate(stored)
    assert protocol.briefings is None
    assert protocol.checksum() == STORED_CHECKSUM
    assert json.loads(protocol.canonical_json()) == stored
    assert "briefings" not in protocol.model_dump(mode="json")


def test_an_empty_briefings_mapping_is_the_same_protocol_as_none() -> None:
    protocol = Protocol.model_validate(stored_body() | {"briefings": {}})
    assert protocol.checksum() == STORED_CHECKSUM


def test_the_preset_carries_the_paper_briefing_into_its_checksum() -> None:
    protocol = paper_ballthrow()
    assert protocol.briefings == {"active": PAPER_ACTIVE_BRIEFING}
    assert "base may move after each of your throws" in PAPER_ACTIVE_BRIEFING
    assert protocol.checksum() != STORED_CHECKSUM
    assert Protocol.model_validate_json(protocol.canonical_json()) == protocol


@pytest.mark.parametrize(
    "briefings",
    [
        {"control": "a condition the protocol does not know"},
        {"active": ""},
        {"active": "x" * (MAX_BRIEFING + 1)},
        {"active": "a\x00b"},
        {"active": 3},
    ],
)
def test_bad_briefings_are_refused(briefings: dict[str, Any]) -> None:
    with pytest.raises(ValidationError):
        Protocol.model_validate(stored_body() | {"briefings": briefings})


def test_a_briefing_for_a_condition_the_study_leaves_out_is_refused() -> None:
    body = stored_body() | {"conditions": ["natural"], "briefings": {"active": "moves"}}
    body["questionnaire"] = None
    with pytest.raises(ValidationError, match="condition the protocol does not have"):
        Protocol.model_validate(body)
