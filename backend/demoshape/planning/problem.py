"""The active-collection MDP's parameters (paper §III-B): intervals, horizon, sigma_d, target."""

from __future__ import annotations

import hashlib
import json
import math
from dataclasses import dataclass
from functools import cached_property
from typing import Any

import numpy as np
from numpy.typing import NDArray

from demoshape.core.targets import validated_counts
from demoshape.core.teacher import transition_matrix


@dataclass(frozen=True)
class CollectionProblem:
    """N intervals, target counts n_targ (their sum is the horizon T) and sigma_d (eq. 4)."""

    target_counts: tuple[int, ...]
    sigma: float

    def __post_init__(self) -> None:
        counts = validated_counts(self.target_counts)
        object.__setattr__(self, "target_counts", tuple(int(c) for c in counts))
        if not math.isfinite(self.sigma) or self.sigma <= 0:
            raise ValueError("sigma must be a positive number")

    @property
    def n_bins(self) -> int:
        """N_intv."""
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
        """P[a, k] of eq. 3-4."""
        return transition_matrix(self.n_bins, self.sigma)

    @cached_property
    def cumulative_transitions(self) -> NDArray[np.float64]:
        """P[a, k] of eq. 3-4 cumulated over k, for drawing the realised interval."""
        return np.cumsum(self.transitions, axis=1)

    def describe(self) -> dict[str, Any]:
        """A JSON-ready description, the identity of the problem."""
        return {
            "n_bins": self.n_bins,
            "horizon": self.horizon,
            "sigma": self.sigma,
            "target_counts": list(self.target_counts),
        }

    def key(self) -> str:
        """A short stable digest of the problem, for cache file names."""
        text = json.dumps(self.describe(), sort_keys=True)
        return hashlib.sha256(text.encode()).hexdigest()[:16]
