"""Monte Carlo evaluation of a planner: its expected e_dev (paper eq. 6) under eq. 3-4.

Each episode starts with no demonstrations; at every step the planner names an interval and
the teacher's demonstration lands in an interval drawn from that row of the transition matrix.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike

from demoshape.core.reward import deviation
from demoshape.planning.base import Planner
from demoshape.planning.problem import CollectionProblem


def evaluate_planner(
    planner: Planner,
    problem: CollectionProblem,
    episodes: int,
    seed: int,
    natural: ArrayLike | None = None,
) -> tuple[float, float]:
    """Mean final e_dev (eq. 6) over ``episodes`` simulated episodes and its standard error.

    The realised interval of each demonstration is drawn from row a_t of the transition
    matrix of eq. 3-4. When the planner gives no guidance (``None``), it is drawn from
    ``natural``, the teacher's own distribution over the intervals, which must then be given.
    Every planner evaluated with the same seed meets the same uniform draws (common random
    numbers), so differences between planners at one seed are paired.
    """
    if episodes < 2:
        raise ValueError("need at least two episodes for a standard error")
    n = problem.n_bins
    rows = np.cumsum(problem.transitions, axis=1)
    free = None
    if natural is not None:
        probabilities = np.asarray(natural, dtype=np.float64)
        if probabilities.shape != (n,) or np.any(probabilities < 0):
            raise ValueError(f"the natural distribution needs {n} non-negative probabilities")
        if not math.isclose(probabilities.sum(), 1.0):
            raise ValueError("the natural distribution must sum to 1")
        free = np.cumsum(probabilities)
    rng = np.random.default_rng(seed)
    uniforms = rng.random((episodes, problem.horizon))
    finals = np.zeros((episodes, n), dtype=np.int64)
    for episode in range(episodes):
        counts = finals[episode]
        for u in uniforms[episode]:
            action = planner.next_interval(counts.copy())
            if action is not None:
                cumulative = rows[action]
            elif free is not None:
                cumulative = free
            else:
                raise ValueError(f"planner {planner.name!r} gives no guidance: pass natural=")
            counts[min(int(np.searchsorted(cumulative, u, side="right")), n - 1)] += 1
    errors = deviation(finals, problem.target)
    return float(errors.mean()), float(errors.std(ddof=1) / math.sqrt(episodes))
