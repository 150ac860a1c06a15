"""A simulated Pepper per test module (``robot``) or per test (``fresh_robot``)."""

from __future__ import annotations

from collections.abc import Iterator

import pytest

from support.simulated_robot import SimulatedRobot


@pytest.fixture(scope="module")
def robot() -> Iterator[SimulatedRobot]:
    """A simulated Pepper shared by a module's tests (each connects an adapter of its own)."""
    simulated = SimulatedRobot(start_pose="1.0,0.5,0.3")
    yield simulated
    simulated.close()


@pytest.fixture
def fresh_robot() -> Iterator[SimulatedRobot]:
    """A simulated Pepper of the test's own, for tests that kill it."""
    simulated = SimulatedRobot()
    yield simulated
    simulated.close()
