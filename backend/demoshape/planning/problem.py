"""The active-collection MDP's parameters (paper §III-B): intervals, horizon, sigma_d, target.

A problem over a grid of two binned features (``core.grid``) is the same MDP over its N1 * N2
cells, with the Kronecker transition matrix: every planner that works over count vectors and a
transition matrix (exact, greedy, PPO) plans on it unchanged. Its description gains the grid and
the per-axis sigmas, so a 1-D problem's identity (cache keys, model files) is what it was.
"""

from __future__ import annotations

import hashlib
import json
import math
from dataclasses import dataclass
from functools import cached_property
from typing import Any

import numpy as np
from numpy.typing import NDArray

from demoshape.core.grid import Shape, check_shape, grid_sigmas, grid_transition_matrix
from demoshape.core.targets import validated_counts
from demoshape.core.teacher import transition_matrix


@dataclass(frozen=True)
class CollectionProblem:
    """N intervals, target counts n_targ (their sum is the horizon T) and sigma_d (eq. 4).

    With ``grid = (N1, N2)`` the intervals are the grid's cells in row-major order, ``sigma``
    is the first axis' sigma_d and ``second_sigma`` the second's (default: ``sigma``).
    """

    target_counts: tuple[int, ...]
    sigma: float
    grid: Shape | None = None
    second_sigma: float | None = None

    def __post_init__(self) -> None:
        counts = validated_counts(self.target_counts)
        object.__setattr__(self, "target_counts", tuple(int(c) for c in counts))
        if not math.isfinite(self.sigma) or self.sigma <= 0:
            raise ValueError("sigma must be a positive number")
        if self.grid is None:
            if self.second_sigma is not None:
                raise ValueError("a second sigma needs a grid")
            return
        shape = check_shape(self.grid)
        if shape[0] * shape[1] != len(counts):
            raise ValueError(
                f"a {shape[0]} x {shape[1]} grid has {shape[0] * shape[1]} cells, "
                f"got {len(counts)} target counts"
            )
        second = self.sigma if self.second_sigma is None else self.second_sigma
        object.__setattr__(self, "grid", shape)
        object.__setattr__(self, "second_sigma", grid_sigmas((self.sigma, second))[1])

    @classmethod
    def from_description(cls, spec: dict[str, Any]) -> CollectionProblem:
        """The problem that :meth:`describe` wrote (``KeyError``, ``TypeError``, ``ValueError``)."""
        counts = tuple(spec["target_counts"])
        if "grid" not in spec:
            return cls(counts, float(spec["sigma"]))
        first, second = (float(s) for s in spec["sigmas"])
        n1, n2 = (int(n) for n in spec["grid"])
        return cls(counts, first, (n1, n2), second)

    @property
    def sigmas(self) -> tuple[float, ...]:
        """sigma_d of each axis: one for intervals, two for a grid."""
        if self.grid is None:
            return (self.sigma,)
        return (self.sigma, self.sigma if self.second_sigma is None else self.second_sigma)

    @property
    def n_bins(self) -> int:
        """N_intv (a grid's number of cells)."""
        return len(self.target_counts)

    @property
    def horizon(self) -> int:
        """T, the number of demonstrations to collect."""
        return sum(self.target_counts)

    @property
    def target(self) -> NDArray[np.int64]:
        """n_targ as an array."""
        return np.asarray(self.target_counts, dtype=np.int64)

    @cached_property
    def transitions(self) -> NDArray[np.float64]:
        """P[a, k] of eq. 3-4 (over a grid's cells: the axes' Kronecker product)."""
        if self.grid is not None:
            return grid_transition_matrix(self.grid, self.sigmas)
        return transition_matrix(self.n_bins, self.sigma)

    @cached_property
    def cumulative_transitions(self) -> NDArray[np.float64]:
        """P[a, k] of eq. 3-4 cumulated over k, for drawing the realised interval."""
        return np.cumsum(self.transitions, axis=1)

    def describe(self) -> dict[str, Any]:
        """A JSON-ready description, the identity of the problem."""
        described: dict[str, Any] = {
            "n_bins": self.n_bins,
            "horizon": self.horizon,
            "sigma": self.sigma,
            "target_counts": list(self.target_counts),
        }
        if self.grid is not None:
            described |= {"grid": list(self.grid), "sigmas": list(self.sigmas)}
        return described

    def key(self) -> str:
        """A short stable digest of the problem, for cache file names."""
        text = json.dumps(self.describe(), sort_keys=True)
        return hashlib.sha256(text.encode()).hexdigest()[:16]


def one_dimensional(problem: CollectionProblem, what: str) -> None:
    """Raise ``ValueError`` when ``what`` (a 1-D planner or rollout) is given a grid problem."""
    if problem.grid is not None:
        raise ValueError(f"the {what} planner works along one feature, not on a grid")
