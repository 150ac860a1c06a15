"""Simulated collection episodes: a planner asks, a model teacher answers (paper eq. 3-4)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from demoshape.core.teacher import sample_position
from demoshape.planning.base import Observation, Planner, decide
from demoshape.planning.problem import CollectionProblem, one_dimensional


@dataclass(frozen=True)
class SimulatedTeacher:
    """A teacher who lands at aim + bias + Normal(0, spread^2), within the valid range.

    The paper's model (eq. 4) is bias 0 and spread sigma_d.
    """

    bias: float
    spread: float


def collect_active(
    planner: Planner,
    problem: CollectionProblem,
    rng: np.random.Generator,
    teacher: SimulatedTeacher | None = None,
) -> NDArray[np.float64]:
    """One episode of T demonstrations; returns each realised position in interval units.

    At every step the planner decides where the teacher should aim from the counts (and, for a
    learning planner, the history) so far; the demonstration lands at a draw from the teacher's
    Gaussian truncated to the valid range, so its interval follows eq. 3.
    """
    one_dimensional(problem, planner.name)
    teacher = teacher or SimulatedTeacher(0.0, problem.sigma)
    counts = np.zeros(problem.n_bins, dtype=np.int64)
    history: list[Observation] = []
    for _ in range(problem.horizon):
        decision = decide(planner, counts, history)
        if decision is None:
            raise ValueError(f"planner {planner.name!r} gives no guidance to collect actively")
        position = sample_position(
            decision.aim, teacher.spread, problem.n_bins, rng, bias=teacher.bias
        )
        history.append(Observation(decision.aim, position))
        counts[min(int(position), problem.n_bins - 1)] += 1
    return np.array([obs.position for obs in history])
