"""A protocol over two features: its preset, validation, classification, instructions and the
refusal of an exact policy too large for the exact planner (its background solve:
test_planner_solves.py)."""

from __future__ import annotations

from typing import Any

import pytest
from pydantic import ValidationError

from demoshape.services import (
    demonstrations,
    enrolment,
    planners,
    session_events,
    sessions,
    studies,
)
from demoshape.services.context import ServiceContext
from demoshape.services.enrolment import OrderOverride
from demoshape.study.errors import InvalidInputError
from demoshape.study.protocol import paper_ballthrow, paper_ballthrow_2d
from demoshape.study.records import Throw, classify
from demoshape.viz.state import state_of
from support.two_features import small_grid_body, small_grid_protocol


def test_the_2d_preset_is_three_by_three_cells_two_each() -> None:
    protocol = paper_ballthrow_2d()
    cells = protocol.grid_binning()
    assert cells is not None and cells.shape == (3, 3)
    assert list(cells.first.edges) == pytest.approx([0.3, 0.7, 1.1, 1.5])
    assert list(cells.second.edges) == pytest.approx([-0.3, -0.1, 0.1, 0.3])
    assert protocol.demonstrations_per_block == 18
    assert protocol.target_counts() == (2,) * 9
    assert protocol.planner.kind == "exact"
    problem = protocol.problem()
    assert problem.grid == (3, 3) and problem.sigmas == (0.5, 0.5)
    assert protocol.geometry.y_limits() == (-0.5, 0.5)


def test_a_one_feature_protocol_dumps_and_checksums_as_before() -> None:
    body = paper_ballthrow().model_dump(mode="json")
    assert "lateral" not in body
    assert not {"natural_base_y", "travel_min_y", "travel_max_y"} & set(body["geometry"])
    # The paper preset's checksum as stored by every study made before two features existed.
    assert paper_ballthrow().checksum() == (
        "9eac2b02dec730fe0bead504df5af82e132c15105bbd2037409c512f2ecb91ca"
    )


@pytest.mark.parametrize(
    ("changes", "message"),
    [
        ({"geometry": paper_ballthrow().geometry.model_dump()}, "y limits"),
        ({"planner": {"kind": "adaptive"}}, "adaptive planner works along one feature"),
        ({"target": {"kind": "counts", "counts": [1, 1, 2]}}, "needs 4 counts"),
    ],
)
def test_a_two_feature_protocol_is_checked(changes: dict[str, Any], message: str) -> None:
    with pytest.raises(ValidationError, match=message):
        small_grid_protocol(**changes)


@pytest.mark.parametrize(
    ("distance", "lateral", "expected"),
    [
        (0.3, -0.3, (True, 0)),
        (0.7, 0.0, (True, 4)),
        (1.52, 0.32, (True, 8)),
        (0.9, 0.36, (False, None)),
        (1.6, 0.0, (False, None)),
        (None, None, (False, None)),
    ],
)
def test_a_throw_outside_either_range_is_invalid(
    distance: float | None, lateral: float | None, expected: tuple[bool, int | None]
) -> None:
    assert classify(paper_ballthrow_2d(), distance, lateral) == expected


@pytest.mark.parametrize(
    ("throw", "field"),
    [
        (Throw(0.9), "lateral_offset_m"),
        (Throw(None, lateral_offset_m=0.1), "lateral_offset_m"),
        (Throw(0.9, lateral_offset_m=11.0), "lateral_offset_m"),
        (Throw(0.9, lateral_offset_m=0.0, robot_base_position_y_m=0.6), "robot_base_position_y_m"),
    ],
)
def test_a_two_feature_throw_needs_both_measurements(
    context: ServiceContext, throw: Throw, field: str
) -> None:
    pid = _participant(context, small_grid_protocol())
    with pytest.raises(InvalidInputError) as caught:
        demonstrations.record(context, pid, throw)
    assert caught.value.field == field


def test_a_one_feature_throw_takes_no_lateral_offset(context: ServiceContext) -> None:
    pid = _participant(context, paper_ballthrow())
    with pytest.raises(InvalidInputError) as caught:
        demonstrations.record(context, pid, Throw(0.9, lateral_offset_m=0.1))
    assert caught.value.field == "lateral_offset_m"
    assert Throw(0.9).fingerprint() == Throw(0.9, None, None, None, None, None).fingerprint()


def test_the_robot_stands_in_x_and_y_for_the_cell_asked_for(context: ServiceContext) -> None:
    pid = _participant(context, small_grid_protocol(), ("active", "natural"))
    session_events.end_familiarisation(context, pid, None)
    asked = set()
    for _ in range(4):
        instruction = sessions.session(context, pid).instruction
        assert instruction.target_cell is not None and instruction.target_interval is not None
        i1, i2 = instruction.target_cell
        assert instruction.target_interval == i1 * 2 + i2
        asked.add(instruction.target_cell)
        distance, lateral = 0.5 + 0.4 * i1, -0.1 + 0.2 * i2
        # The target area at (0.7, 0): the robot stands so it lies at the cell's centre.
        assert instruction.base_position_m == pytest.approx(0.7 - distance)
        assert instruction.base_position_y_m == pytest.approx(-lateral)
        assert instruction.robot_to_target_y_m == pytest.approx(lateral)
        assert instruction.target_lateral_m == pytest.approx((lateral - 0.1, lateral + 0.1))
        recorded = demonstrations.record(context, pid, Throw(distance, lateral_offset_m=lateral))
        demo = recorded.demonstration
        assert demo.interval == i1 * 2 + i2 and demo.valid
        assert demo.target_cell == [i1, i2]
        assert demo.robot_base_position_y_m == pytest.approx(-lateral)
        assert demo.lateral_offset_m == lateral
    assert asked == {(0, 0), (0, 1), (1, 0), (1, 1)}
    view = sessions.session(context, pid).view
    block = next(s for s in view.steps if s.step.condition == "active" and s.complete)
    assert block.counts == (1, 1, 1, 1) and block.deviation == 0.0


def test_natural_collection_keeps_the_robot_on_the_throw_line(context: ServiceContext) -> None:
    pid = _participant(context, small_grid_protocol(), ("natural", "active"))
    session_events.end_familiarisation(context, pid, None)
    instruction = sessions.session(context, pid).instruction
    assert instruction.target_cell is None
    assert instruction.base_position_y_m == 0.0 and instruction.robot_to_target_y_m == 0.0
    moved = Throw(0.9, lateral_offset_m=0.15, robot_base_position_y_m=0.05)
    assert demonstrations.record(context, pid, moved).demonstration.robot_base_position_y_m == 0.05
    assert sessions.session(context, pid).instruction.base_offset_y_m == -0.05


def test_a_policy_too_large_for_the_exact_planner_is_refused(
    context: ServiceContext, monkeypatch: pytest.MonkeyPatch
) -> None:
    too_large = small_grid_body(demonstrations_per_block=100, target={"kind": "uniform"})
    monkeypatch.setattr(planners, "MAX_GRID_WORK", 1000)
    with pytest.raises(InvalidInputError, match="use a PPO model"):
        studies.create_study(context, small_grid_protocol(**too_large))


def _participant(
    context: ServiceContext, protocol: Any, conditions: tuple[str, ...] = ("natural", "active")
) -> int:
    study = studies.create_study(context, protocol)
    override = OrderOverride(conditions, ("forward", "backward"), "test order")
    return enrolment.enrol(context, study.id, override).id


def test_the_3d_page_shows_the_distance_along_a_grid(context: ServiceContext) -> None:
    pid = _participant(context, small_grid_protocol(), ("active", "natural"))
    session_events.end_familiarisation(context, pid, None)
    snapshot = sessions.session(context, pid)
    cell = snapshot.instruction.target_cell
    assert cell is not None
    demonstrations.record(context, pid, Throw(0.5, lateral_offset_m=0.1))
    drawn = state_of(context, sessions.session(context, pid))
    assert drawn.counts == (1, 0) and drawn.target_counts == (2, 2)
    assert state_of(context, snapshot).target_interval == cell[0]
