"""Throws from joint trajectories: the simulator, the closed form and the robot's position."""

from __future__ import annotations

import numpy as np
import pytest

from demoshape.sim.kinematics import hand_positions
from demoshape.sim.parametric import swing_trajectory
from demoshape.sim.release import ReleaseRule
from demoshape.sim.rollout import (
    BallisticSimulator,
    ThrowConfig,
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
    slow = ThrowConfig(period_s=0.14)
    assert closed_form_landing_distance(q, slow) < closed_form_landing_distance(q) - 0.2


def test_last_sample_rule_uses_the_end_of_the_trajectory() -> None:
    q = swing_trajectory(1.0)
    release = release_of(q, ThrowConfig(rule=ReleaseRule.LAST_SAMPLE))
    assert release.index == len(q) - 1
    assert release.velocity == pytest.approx(np.zeros(3))  # the arm holds still at the end


@pytest.mark.parametrize(
    "bad", [np.zeros((30, 4)), np.zeros((1, 5)), np.full((30, 5), np.inf), np.zeros(5)]
)
def test_rejects_malformed_trajectories(simulator: BallisticSimulator, bad: np.ndarray) -> None:
    with pytest.raises(ValueError):
        simulator.throw(bad)
