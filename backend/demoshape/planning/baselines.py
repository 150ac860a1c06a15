"""Baseline planners: natural collection (no guidance) and one-step greedy lookahead."""

from __future__ import annotations

import hashlib
import json

import numpy as np
from numpy.typing import NDArray

from demoshape.planning.problem import CollectionProblem


class NaturalPlanner:
    """No guidance: the robot stays where it is (paper §IV, natural data collection)."""

    name = "natural"
    checksum = hashlib.sha256(b"natural").hexdigest()

    def next_interval(self, counts: NDArray[np.int64]) -> int | None:
        """Always ``None``: the teacher is not asked for any interval."""
        return None


class GreedyPlanner:
    """One-step lookahead: the interval that minimises the expected e_dev after one more draw.

    With n' = n + e_j drawn from row a of the transition matrix (eq. 3-4), it picks
    argmin_a sum_j P[a, j] sum_i |n_targ^i - n'^i| (ties to the lower interval).
    """

    name = "greedy"

    def __init__(self, problem: CollectionProblem) -> None:
        self.problem = problem
        text = json.dumps({"planner": "greedy", **problem.describe()}, sort_keys=True)
        self.checksum = hashlib.sha256(text.encode()).hexdigest()

    def next_interval(self, counts: NDArray[np.int64]) -> int | None:
        """The greedy interval for ``counts``."""
        counts = np.asarray(counts, dtype=np.int64)
        if counts.shape != (self.problem.n_bins,):
            raise ValueError(f"expected {self.problem.n_bins} counts, got shape {counts.shape}")
        gap = np.abs(self.problem.target - counts)
        # Adding one to interval j changes its gap by +1 if it is already full, else by -1.
        change = np.where(counts >= self.problem.target, 1.0, -1.0)
        expected_change = self.problem.transitions @ change
        return int(np.argmin(np.round(gap.sum() + expected_change, 12)))
