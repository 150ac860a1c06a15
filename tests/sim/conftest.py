"""Shared fixtures of the sim tests: the paper's recordings when ../shared holds them."""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path

import pytest

from demoshape.analysis.paper_data import Demonstration, read_paper_data
from demoshape.sim.rollout import BallisticSimulator

PAPER_FORWARD = (
    Path(__file__).resolve().parents[2] / ".." / "shared" / "data" / "paper-ballthrow" / "forward"
)
needs_paper_data = pytest.mark.skipif(
    not PAPER_FORWARD.exists(), reason="the paper's recordings (../shared) are not present"
)


@pytest.fixture(scope="session")
def paper_throws() -> list[Demonstration]:
    """All forward throws of both conditions (408 when the data are complete)."""
    dataset = read_paper_data(PAPER_FORWARD)
    return [demo for data in dataset.participants for demo in data.demonstrations]


@pytest.fixture
def simulator() -> Iterator[BallisticSimulator]:
    """A fresh ball simulator, closed after the test."""
    with BallisticSimulator() as sim:
        yield sim
