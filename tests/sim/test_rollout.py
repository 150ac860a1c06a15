"""Throws from joint trajectories: the simulator, the closed form and the robot's position."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from demoshape.sim.kinematics import hand_positions, within_limits
from demoshape.sim.parametric import BACKWARD_STYLE, swing_trajectory
from demoshape.sim.release import ReleaseRule
from demoshape.sim.tasks import task_config
from demoshape.sim.throw_simulator import (
    DEFAULT_CONFIG,
    BallisticSimulator,
    closed_form_landing_distance,
    release_of,
)


@pytest.mark.parametrize("effort", [0.3, 0.6, 1.0])
def test_simulated_landing_matches_the_closed_form(
    simulator: BallisticSimulator, effort: float
) -> None:
    q = swing_trajectory(effort)
    assert simulator.landing_distance(q) == pytest.approx(closed_form_landing_distance(q), abs=0.01)


def test_landing_is_measured_from_the_robot(simulator: BallisticSimulator) -> None:
    q = swing_trajectory(0.7)
    home = simulator.throw(q)
    moved = simulator.throw(q, base_x=1.3)
    assert moved.landing_distance_m == pytest.approx(home.landing_distance_m, abs=1e-9)
    assert moved.flight.landing_point[0] == pytest.approx(home.flight.landing_point[0] + 1.3)
    assert moved.hand_path == pytest.approx(hand_positions(q, base_x=1.3))


def test_five_arm_columns_throw_like_six(simulator: BallisticSimulator) -> None:
    q = swing_trajectory(0.5)
    assert simulator.landing_distance(q[:, :5]) == simulator.landing_distance(q)


def test_a_trajectory_beyond_the_joint_limits_is_thrown_as_the_robot_plays_it(
    simulator: BallisticSimulator,
) -> None:
    q = swing_trajectory(0.9)
    q[:, 3] -= 3.0  # the elbow asked far past its limit, as a stray BC rollout asks
    played = within_limits(q)
    assert np.all(played[:, 3] > q[:, 3])
    assert simulator.landing_within_limits(q) == simulator.landing_distance(played)
    assert simulator.landing_within_limits(q) != simulator.landing_distance(q)
    inside = swing_trajectory(0.9)
    assert simulator.landing_within_limits(inside) == simulator.landing_distance(inside)


def test_deterministic(simulator: BallisticSimulator) -> None:
    q = swing_trajectory(0.8)
    first = simulator.throw(q)
    simulator.throw(swing_trajectory(0.2))
    assert simulator.throw(q).landing_distance_m == first.landing_distance_m
    with BallisticSimulator() as other:
        assert other.throw(q).landing_distance_m == first.landing_distance_m


def test_release_leaves_from_the_hand(simulator: BallisticSimulator) -> None:
    q = swing_trajectory(0.9)
    outcome = simulator.throw(q)
    assert outcome.flight.positions[0] == pytest.approx(outcome.hand_path[outcome.release.index])
    assert outcome.release.velocity[0] > 0


def test_a_slower_time_base_throws_shorter() -> None:
    q = swing_trajectory(0.8)
    slow = replace(DEFAULT_CONFIG, release=replace(DEFAULT_CONFIG.release, period_s=0.14))
    assert closed_form_landing_distance(q, slow) < closed_form_landing_distance(q) - 0.2


def test_last_sample_rule_uses_the_end_of_the_trajectory() -> None:
    q = swing_trajectory(1.0)
    last = replace(DEFAULT_CONFIG.release, rule=ReleaseRule.LAST_SAMPLE)
    release = release_of(q, replace(DEFAULT_CONFIG, release=last))
    assert release.index == len(q) - 1
    # the arm holds still at the end: only the push speed is left
    assert release.velocity == pytest.approx([DEFAULT_CONFIG.release.push_speed_m_s, 0.0, 0.0])


@pytest.mark.parametrize(
    "bad", [np.zeros((30, 4)), np.zeros((1, 5)), np.full((30, 5), np.inf), np.zeros(5)]
)
def test_rejects_malformed_trajectories(simulator: BallisticSimulator, bad: np.ndarray) -> None:
    with pytest.raises(ValueError):
        simulator.throw(bad)


def test_a_backward_throw_lands_behind_the_robot_measured_along_the_throw() -> None:
    backward = task_config("backward")
    q = swing_trajectory(0.8, BACKWARD_STYLE)
    with BallisticSimulator(backward) as sim:
        outcome = sim.throw(q, base_x=0.5)
    assert outcome.flight.landing_point[0] < 0.5 - 0.3
    assert outcome.landing_distance_m == pytest.approx(0.5 - outcome.flight.landing_point[0])
    assert outcome.landing_distance_m == pytest.approx(
        closed_form_landing_distance(q, backward), abs=0.01
    )
