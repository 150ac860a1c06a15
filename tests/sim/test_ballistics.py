"""Ball flight in pybullet against the closed-form projectile; contact; determinism."""

from __future__ import annotations

import numpy as np
import pytest

from demoshape.sim.ballistics import (
    BALL_RADIUS_M,
    GRAVITY_M_S2,
    BallFlightSimulator,
    projectile_landing,
)

RELEASES = [
    ([0.0, -0.16, 1.2], [2.0, 0.0, 1.0]),
    ([-0.1, -0.16, 1.22], [2.6, -0.03, 2.6]),  # a long, high throw: 2.3 m
    ([0.25, -0.16, 0.9], [1.0, 0.2, -1.5]),  # thrown downwards
    ([0.0, 0.0, 0.5], [0.0, 0.0, 0.0]),  # dropped
]


@pytest.mark.parametrize(("position", "velocity"), RELEASES)
def test_matches_the_closed_form_projectile_within_a_centimetre(
    position: list[float], velocity: list[float]
) -> None:
    with BallFlightSimulator() as sim:
        flight = sim.fly(position, velocity)
    expected, t = projectile_landing(position, velocity)
    assert np.linalg.norm(flight.landing_point - expected) < 0.01
    assert flight.landing_time_s == pytest.approx(t, abs=0.002)


def test_closed_form_by_hand() -> None:
    # Dropped from 1.025 m: the ball's bottom falls 1 m, t = sqrt(2 / g).
    point, t = projectile_landing([0.3, 0.0, 1.0 + BALL_RADIUS_M], [0.0, 0.0, 0.0])
    assert t == pytest.approx(np.sqrt(2 / GRAVITY_M_S2))
    assert point == pytest.approx([0.3, 0.0, BALL_RADIUS_M])
    # Horizontal throw at 2 m/s from the same height lands 2 t further.
    point, _ = projectile_landing([0.0, 0.0, 1.0 + BALL_RADIUS_M], [2.0, 0.0, 0.0])
    assert point[0] == pytest.approx(2 * np.sqrt(2 / GRAVITY_M_S2))


def test_contact_is_interpolated_between_the_last_two_steps() -> None:
    step = 1 / 50  # coarse on purpose: one step is 6 cm of horizontal travel
    with BallFlightSimulator(time_step_s=step) as sim:
        flight = sim.fly([0.0, 0.0, 0.6], [3.0, 0.0, 0.0])
    n = len(flight.times_s) - 1
    assert flight.landing_point[2] == pytest.approx(BALL_RADIUS_M)
    assert (n - 1) * step < flight.landing_time_s <= n * step
    before = flight.positions[-2]
    assert before[2] > BALL_RADIUS_M
    assert before[0] < flight.landing_point[0] < before[0] + 3.0 * step + 1e-9
    expected, _ = projectile_landing([0.0, 0.0, 0.6], [3.0, 0.0, 0.0])
    # Within half a step's travel of the exact contact, not a whole step late.
    assert abs(flight.landing_point[0] - expected[0]) < 0.5 * 3.0 * step


def test_same_inputs_same_flight() -> None:
    with BallFlightSimulator() as a, BallFlightSimulator() as b:
        first = a.fly(*RELEASES[1])
        a.fly(*RELEASES[2])
        again = a.fly(*RELEASES[1])
        other = b.fly(*RELEASES[1])
    for flight in (again, other):
        assert np.array_equal(flight.positions, first.positions)
        assert flight.landing_time_s == first.landing_time_s


def test_flight_path_starts_at_the_release_and_ends_at_the_contact() -> None:
    with BallFlightSimulator() as sim:
        flight = sim.fly(*RELEASES[0])
    assert flight.positions[0] == pytest.approx(RELEASES[0][0])
    assert flight.positions[-1] == pytest.approx(flight.landing_point)
    assert np.all(np.diff(flight.times_s) > 0)
    assert np.all(flight.positions[:-1, 2] > BALL_RADIUS_M)


def test_refuses_a_start_below_the_floor() -> None:
    with BallFlightSimulator() as sim, pytest.raises(ValueError, match="below the floor"):
        sim.fly([0.0, 0.0, 0.01], [1.0, 0.0, 0.0])
    with pytest.raises(ValueError, match="below the floor"):
        projectile_landing([0.0, 0.0, 0.0], [1.0, 0.0, 0.0])
