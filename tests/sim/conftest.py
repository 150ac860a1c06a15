"""Shared fixtures of the sim tests: the paper's recordings when ../shared holds them."""

from __future__ import annotations

from collections.abc import Iterator

import pytest

from demoshape.analysis.paper_data import Demonstration, read_paper_data
from demoshape.sim.throw_simulator import BallisticSimulator
from support.shared_data import FORWARD


@pytest.fixture(scope="session")
def paper_throws() -> list[Demonstration]:
    """All forward throws of both conditions (408 when the data are complete)."""
    dataset = read_paper_data(FORWARD)
    return [demo for data in dataset.participants for demo in data.demonstrations]


@pytest.fixture
def simulator() -> Iterator[BallisticSimulator]:
    """A fresh ball simulator, closed after the test."""
    with BallisticSimulator() as sim:
        yield sim
