"""The paper's protocol preset, its validation and its checksum."""

from __future__ import annotations

from typing import Any

import pytest
from pydantic import ValidationError

from demoshape.study.protocol import Protocol, paper_ballthrow
from demoshape.study.records import classify


def test_the_paper_preset_is_the_papers_protocol() -> None:
    protocol = paper_ballthrow()
    assert [t.id for t in protocol.tasks] == ["forward", "backward"]
    assert protocol.conditions == ["natural", "active"]
    assert protocol.demonstrations_per_block == 12
    assert protocol.binning().n_bins == 6
    assert protocol.target_counts() == (2, 2, 2, 2, 2, 2)
    assert protocol.sigma_d == 0.5
    assert protocol.planner.kind == "exact"
    assert protocol.planner.objective == "deviation"
    assert protocol.familiarisation.consecutive_valid == 3
    assert protocol.familiarisation.time_limit_s == 300
    assert protocol.questionnaire is not None
    assert protocol.questionnaire.after_condition == 1
    assert protocol.questionnaire.scale_max == 5
    assert len(protocol.questionnaire.items) == 3


@pytest.mark.parametrize(
    ("distance", "valid", "interval"),
    [
        (0.3, True, 0),
        (0.5, True, 1),
        (0.9, True, 3),
        (1.5, True, 5),
        (0.28, True, 0),
        (1.52, True, 5),
        (0.27, False, None),
        (1.53, False, None),
        (None, False, None),
    ],
)
def test_valid_area(distance: float | None, valid: bool, interval: int | None) -> None:
    """The valid area plus the ball's radius: a ball touching the line counts (§V-B.1)."""
    assert classify(paper_ballthrow(), distance) == (valid, interval)


def _with(**changes: Any) -> dict[str, Any]:
    body = paper_ballthrow().model_dump(mode="json")
    body.update(changes)
    return body


@pytest.mark.parametrize(
    "body",
    [
        _with(demonstrations_per_block=13, target={"kind": "counts", "counts": [2] * 6}),
        _with(conditions=["active", "active"]),
        _with(conditions=["natural", "random"]),
        _with(target={"kind": "counts", "counts": [1, 1, 1]}),
        _with(sigma_d=0.0),
        _with(
            geometry={
                "natural_base_x": 2.0,
                "target_area_distance": 0.9,
                "travel_min": -0.5,
                "travel_max": 0.5,
            }
        ),
        _with(feature={"low": 0.3, "high": 1.5, "interval": 0.25, "plausible_max": 10}),
        _with(questionnaire={"items": [{"id": "a", "text": "x"}], "after_condition": 3}),
        _with(unknown_field=1),
    ],
)
def test_inconsistent_protocols_are_refused(body: dict[str, Any]) -> None:
    with pytest.raises(ValidationError):
        Protocol.model_validate(body)


def test_the_checksum_is_stable_and_covers_every_field() -> None:
    protocol = paper_ballthrow()
    assert protocol.checksum() == paper_ballthrow().checksum()
    assert Protocol.model_validate_json(protocol.canonical_json()).checksum() == protocol.checksum()
    other = protocol.model_copy(update={"sigma_d": 0.4})
    assert other.checksum() != protocol.checksum()
