"""A small protocol over two features for tests: the 2-D preset on a 2 x 2 grid, T = 4, and a
participant of it in its first, active, block."""

from __future__ import annotations

from typing import Any

from demoshape.client import ApiClient
from demoshape.study.protocol import Protocol, paper_ballthrow_2d


def small_grid_body(**changes: Any) -> dict[str, Any]:
    """The ``paper-ballthrow-2d`` preset's body on 2 x 2 cells of 0.4 m x 0.2 m over
    [0.3, 1.1] m x [-0.2, 0.2] m, one demonstration a cell, then ``changes``."""
    body = paper_ballthrow_2d().model_dump(mode="json")
    body["name"] = "Two features, small"
    body["demonstrations_per_block"] = 4
    body["feature"] |= {"high": 1.1}
    body["lateral"] |= {"low": -0.2, "high": 0.2}
    body["geometry"] |= {"target_area_distance": 0.7}
    return body | changes


def solved_in_background_body(**changes: Any) -> dict[str, Any]:
    """:func:`small_grid_body` with 63 demonstrations a block: just more work than a request
    may solve (``planners.MAX_EXACT_WORK``), so a server solves it off the request path
    (about 0.3 s alone)."""
    return small_grid_body(demonstrations_per_block=63, target={"kind": "uniform"}) | changes


def small_grid_protocol(**changes: Any) -> Protocol:
    """:func:`small_grid_body` as a protocol."""
    return Protocol.model_validate(small_grid_body(**changes))


def in_active_block(api: ApiClient, **changes: Any) -> tuple[int, int]:
    """A study of :func:`small_grid_body` (with ``changes``) and a participant enrolled to start
    with the active condition and the forward task, past familiarisation.

    Returns (study id, participant id)."""
    response = api.raw.create_study(protocol=small_grid_body(**changes))
    assert response.status_code == 201, response.text
    study_id = int(response.json()["id"])
    enrolled = api.enrol(
        study_id,
        condition_order=["active", "natural"],
        task_order=["forward", "backward"],
        override_reason="test order",
    )
    pid = int(enrolled["id"])
    api.end_familiarisation(pid)
    return study_id, pid
