"""What the 3D page says: intervals named by their range in metres, the target area and the
asked interval labelled, a legend, and a "last landing" of the current step only."""

from __future__ import annotations

import numpy as np
import pytest

from demoshape.services import demonstrations, sessions
from demoshape.services.context import ServiceContext
from demoshape.sim.kinematics import hand_positions
from demoshape.sim.throw_simulator import BallisticSimulator
from demoshape.study.records import Throw
from demoshape.viz.live import VizHandle
from demoshape.viz.motion import REST_ARM, rest_hand, throw_motion
from demoshape.viz.scene import LEGEND, interval_label_positions, outline_bars
from demoshape.viz.state import LatestThrow, current_landing, metres, state_of
from viz.steps import enrol_active_first, practise, wait_for


def test_an_interval_is_named_by_its_range_in_metres() -> None:
    assert metres((0.7, 0.8)) == "0.70–0.80 m"
    assert metres((0.3, 0.4000000001)) == "0.30–0.40 m"


def test_interval_labels_alternate_between_two_rows_in_front() -> None:
    positions = interval_label_positions(0.3, 0.1, 4)
    assert [round(x, 3) for x, _, _ in positions] == [0.35, 0.45, 0.55, 0.65]
    rows = [y for _, y, _ in positions]
    assert rows[0] == rows[2] < 0 and rows[1] == rows[3] < rows[0]


def test_the_target_area_is_outlined_so_the_stripe_inside_shows() -> None:
    bars = outline_bars(0.2, 0.6)
    xs = sorted(round(p[0], 3) for p, _ in bars)
    ys = sorted(round(p[1], 3) for p, _ in bars)
    assert xs == [-0.1, 0.0, 0.0, 0.1] and ys == [-0.3, 0.0, 0.0, 0.3]
    # Thin bars: together they cover less than a third of the area.
    assert sum(d[0] * d[1] for _, d in bars) < 0.2 * 0.6 / 3


def test_a_throw_without_a_trajectory_leaves_the_drawn_hand() -> None:
    hand = rest_hand()
    np.testing.assert_allclose(hand, hand_positions(REST_ARM)[0])
    latest = LatestThrow(1, "backward", -1, 0.2, 0.9, True, None)
    with BallisticSimulator() as simulator:
        motion = throw_motion(latest, 0.2, -1, simulator)
    start, end = motion.flight_positions[0], motion.flight_positions[-1]
    # Thrown against x from 0.2 m: the hand's point mirrored about the base, then 0.9 m away.
    np.testing.assert_allclose(start, (0.2 - hand[0], -hand[1], hand[2]))
    assert end[0] == pytest.approx(0.2 - 0.9)


def test_last_landing_belongs_to_the_current_step(context: ServiceContext) -> None:
    pid = enrol_active_first(context)
    assert current_landing(sessions.session(context, pid).view) is None
    demonstrations.record(context, pid, Throw(landing_distance_m=0.95))
    practice = current_landing(sessions.session(context, pid).view)
    assert practice is not None and practice.distance_m == 0.95
    demonstrations.record(context, pid, Throw(landing_distance_m=1.0))
    demonstrations.record(context, pid, Throw(landing_distance_m=1.0))
    # Familiarisation is over: the block starts with no landing, though a throw is drawn.
    snapshot = sessions.session(context, pid)
    state = state_of(context, snapshot)
    assert state.latest is not None and state.landing is None
    block_index = snapshot.view.current.step.index if snapshot.view.current else -1
    # A whole block of throws; the next block starts empty again.
    for _ in range(60):
        demonstrations.record(context, pid, Throw(landing_distance_m=0.8))
        view = sessions.session(context, pid).view
        if view.current is None or view.current.step.index != block_index:
            break
    assert view.current is not None and view.current.step.index != block_index
    assert current_landing(view) is None
    demonstrations.record(context, pid, Throw(landing_distance_m=0.62))
    landing = current_landing(sessions.session(context, pid).view)
    assert landing is not None and landing.distance_m == 0.62 and landing.valid
    drawn = state_of(context, sessions.session(context, pid)).latest
    assert drawn is not None and landing.x_m == pytest.approx(
        drawn.base_position_m + drawn.direction * 0.62
    )


def test_the_page_labels_intervals_target_and_asked(
    viz: VizHandle, context: ServiceContext
) -> None:
    pid = enrol_active_first(context)
    practise(context, pid)
    wait_for(lambda: viz.state is not None and viz.state.target_interval is not None, 10.0)
    state = viz.state
    assert state is not None and state.target_interval is not None
    asked = metres(state.interval_range_m(state.target_interval))
    texts = [label.text for label in viz.scene.interval_labels if label.visible]
    # The paper's protocol: six intervals of 0.20 m from 0.30 m, the asked one marked.
    named = [f"{a:.2f}–{a + 0.2:.2f} m" for a in (0.3, 0.5, 0.7, 0.9, 1.1, 1.3)]
    named[state.target_interval] = f"asked: {asked}"
    assert texts == named
    assert viz.scene.target_label.text == "target area"
    assert viz.scene.legend.content == LEGEND
    status = viz.scene.status.content
    assert f"asked: {asked}" in status and "interval " not in status
    # The block has no throw yet: the practice throws' landing is not shown.
    assert "last landing: -" in status and not viz.scene.landing.visible
    # The histogram's legend shows the series' names only, never "--" values.
    assert viz.scene.histogram.legend == {"live": False}
