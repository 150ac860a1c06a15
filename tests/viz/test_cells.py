"""The 3D page over two features: the grid on the floor, each cell's count against target."""

from __future__ import annotations

import pytest

from demoshape.services import demonstrations, enrolment, session_events, sessions, studies
from demoshape.services.context import ServiceContext
from demoshape.services.enrolment import OrderOverride
from demoshape.study.records import Throw
from demoshape.viz import VizHandle
from demoshape.viz.cells import cell_colour, cell_label
from two_features import small_grid_protocol
from viz.conftest import wait_for


def test_a_cell_is_grey_green_red_or_asked() -> None:
    assert cell_colour(0, 2, False) == (203, 213, 225)
    assert cell_colour(2, 2, False) == (34, 197, 94)
    assert cell_colour(3, 2, False) == (220, 38, 38)
    assert cell_colour(0, 2, True) == (250, 204, 21)
    assert cell_label(1, 2) == "1/2"


def test_the_grid_lies_on_the_floor_with_counts_against_target(
    viz: VizHandle, context: ServiceContext
) -> None:
    study = studies.create_study(context, small_grid_protocol())
    override = OrderOverride(("active", "natural"), ("forward", "backward"), "3D page test")
    pid = enrolment.enrol(context, study.id, override).id
    session_events.end_familiarisation(context, pid, None)
    instruction = sessions.session(context, pid).instruction
    assert instruction.target_cell is not None and instruction.target_interval is not None
    i, j = instruction.target_cell
    throw = Throw(0.5 + 0.4 * i, lateral_offset_m=-0.1 + 0.2 * j)
    demonstrations.record(context, pid, throw)
    wait_for(
        lambda: (
            viz.state is not None
            and viz.state.participant_id == pid
            and viz.state.cells is not None
            and sum(viz.state.cells.counts) == 1
        ),
        3.0,
    )
    overlay = viz.scene.cells
    wait_for(lambda: sorted(label.text for label in overlay.labels) == ["0/1"] * 3 + ["1/1"], 3.0)
    filled = overlay.labels.index(next(lb for lb in overlay.labels if lb.text == "1/1"))
    assert filled == instruction.target_interval
    x, y, _ = (float(v) for v in overlay.tiles[filled].position)
    assert (x, y) == pytest.approx((0.5 + 0.4 * i, -0.1 + 0.2 * j))
    assert all(tile.visible for tile in overlay.tiles)
