"""Simulated collection episodes: a planner asks, a model teacher answers (paper eq. 3-4)."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from demoshape.core.teacher import sample_position
from demoshape.planning.base import Planner
from demoshape.planning.problem import CollectionProblem


def collect_active(
    planner: Planner, problem: CollectionProblem, rng: np.random.Generator
) -> NDArray[np.float64]:
    """One episode of T demonstrations; returns each realised position in interval units.

    At every step the planner names an interval from the counts so far, and the teacher's
    demonstration lands at a draw from Normal(centre, sigma_d) truncated to the valid range.
    """
    counts = np.zeros(problem.n_bins, dtype=np.int64)
    positions = np.empty(problem.horizon)
    for step in range(problem.horizon):
        interval = planner.next_interval(counts)
        if interval is None:
            raise ValueError(f"planner {planner.name!r} gives no guidance to collect actively")
        position = sample_position(interval + 0.5, problem.sigma, problem.n_bins, rng)
        positions[step] = position
        counts[min(int(position), problem.n_bins - 1)] += 1
    return positions
