"""The 3D page over two features: the grid on the floor, each cell's count against target, and
the robot drawn at the instruction's y."""

from __future__ import annotations

from dataclasses import replace

import pytest

from demoshape.services import demonstrations, enrolment, session_events, sessions, studies
from demoshape.services.context import ServiceContext
from demoshape.services.enrolment import OrderOverride
from demoshape.study.records import Throw
from demoshape.viz.cells import cell_centre, cell_colour, cell_label
from demoshape.viz.live import VizHandle
from demoshape.viz.motion import move_motion
from demoshape.viz.state import CellsView, VizState
from support.two_features import small_grid_protocol
from viz.steps import wait_for


def test_a_cell_is_grey_green_red_or_asked() -> None:
    assert cell_colour(0, 2, False) == (203, 213, 225)
    assert cell_colour(2, 2, False) == (34, 197, 94)
    assert cell_colour(3, 2, False) == (220, 38, 38)
    assert cell_colour(0, 2, True) == (250, 204, 21)
    assert cell_label(1, 2) == "1/2"


def _grid_participant(context: ServiceContext) -> int:
    """A participant of the small grid study, in its active block."""
    study = studies.create_study(context, small_grid_protocol())
    override = OrderOverride(("active", "natural"), ("forward", "backward"), "3D page test")
    pid = enrolment.enrol(context, study.id, override).id
    session_events.end_familiarisation(context, pid, None)
    return pid


def test_the_grid_lies_on_the_floor_with_counts_against_target(
    viz: VizHandle, context: ServiceContext
) -> None:
    pid = _grid_participant(context)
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


def test_a_drive_sideways_is_drawn_from_one_y_to_the_other() -> None:
    motion = move_motion(1, 0.2, 1, 0.2, (0.1, -0.1))
    assert motion.move_s == pytest.approx(0.2 / 0.3)
    assert motion.pose_at(0.0).base_y == pytest.approx(0.1)
    assert motion.pose_at(motion.duration_s / 2).base_y == pytest.approx(0.0, abs=1e-9)
    end = motion.pose_at(motion.duration_s)
    assert (end.base_x, end.base_y) == pytest.approx((0.2, -0.1))


def test_the_robot_stands_at_the_instructions_y(viz: VizHandle, context: ServiceContext) -> None:
    pid = _grid_participant(context)
    instruction = sessions.session(context, pid).instruction
    y = instruction.base_position_y_m
    assert y is not None and abs(y) > 0.05 and instruction.target_cell is not None
    wait_for(
        lambda: (
            viz.state is not None
            and viz.state.participant_id == pid
            and viz.state.commanded_base_y_m == y
        ),
        3.0,
    )
    wait_for(lambda: abs(viz.scene.displayed_base_y_m - y) < 1e-9 and not viz.scene.animating, 20.0)
    close = {"rel": 1e-5, "abs": 1e-8}  # viser keeps a node within np.allclose of its target
    assert viz.scene.robot_frame.position[1] == pytest.approx(y, **close)
    assert viz.scene.valid_area.position[1] == pytest.approx(y, **close)
    i, j = instruction.target_cell
    lateral = -0.1 + 0.2 * j
    demonstrations.record(context, pid, Throw(0.5 + 0.4 * i, lateral_offset_m=lateral))
    wait_for(lambda: viz.scene.landing.visible, 3.0)
    # The landing lies the lateral offset (world y, as the instruction measures it) from the robot.
    assert viz.scene.landing.position[1] == pytest.approx(y + lateral, **close)


def test_a_backward_block_mirrors_the_cells_in_its_turned_frame() -> None:
    cells = CellsView((-0.2, 0.2), 0.2, (0, 0, 0, 0), (1, 1, 1, 1), None)
    forward = VizState(
        participant_id=1,
        code="P",
        state="block",
        task="forward",
        direction=1,
        condition="active",
        commanded_base_m=0.0,
        counts=(0, 0),
        target_counts=(2, 2),
        target_interval=None,
        valid_range_m=(0.3, 1.1),
        interval_m=0.4,
        target_area_x_m=0.7,
        latest=None,
        landing=None,
        cells=cells,
    )
    backward = replace(forward, task="backward", direction=-1)
    assert cell_centre(forward, cells, 1) == pytest.approx((0.5, 0.1))
    # Turned around (yaw pi), local y = -0.1 is world y = +0.1 from the robot: the same side.
    assert cell_centre(backward, cells, 1) == pytest.approx((0.5, -0.1))
