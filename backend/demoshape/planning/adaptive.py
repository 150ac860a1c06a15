"""Planners that aim anywhere and model the teacher: ``adaptive`` and the simulation's ``oracle``.

The paper's planner asks for interval centres and assumes every teacher lands around them with
one fixed spread (eq. 4; its §VI names this limitation). Here the robot may stand anywhere its
travel allows, so it picks an aim point from a fine grid, and the response model is
P(i_real | aim, bias, spread):

* ``adaptive`` re-plans at every step, exactly (backward induction over the demonstrations left),
  with the posterior predictive response of :class:`TeacherPosterior` learnt from this teacher's
  (aim, landing) pairs so far; it is a pure function of the counts and that history, so a server
  derives it from what is stored.
* ``oracle`` knows the simulated teacher's true bias and spread and solves once: a reference for
  simulations, never offered in a study.
"""

from __future__ import annotations

import hashlib
import json
from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy.typing import NDArray

from demoshape.core.teacher import response_probabilities
from demoshape.planning.base import Observation, PlannerDecision
from demoshape.planning.induction import Induction, Objective, backward_induction
from demoshape.planning.problem import CollectionProblem, one_dimensional
from demoshape.planning.teacher_estimation import TeacherPosterior

AIM_STEP = 0.1


def aim_grid(
    n_bins: int, low: float | None = None, high: float | None = None
) -> NDArray[np.float64]:
    """Aim points every ``AIM_STEP`` interval units, by default from -1 to N + 1.

    The margin beyond the valid range lets the robot compensate a teacher who throws short or
    long; a study narrows the grid to the robot's travel limits.
    """
    lo = -1.0 if low is None else low
    hi = n_bins + 1.0 if high is None else high
    if not hi >= lo:
        raise ValueError("the aim range is empty")
    count = int(np.floor((hi - lo) / AIM_STEP + 1e-9)) + 1
    return np.asarray(lo + AIM_STEP * np.arange(count), dtype=np.float64)


def _checksum(payload: dict[str, Any]) -> str:
    return hashlib.sha256(json.dumps(payload, sort_keys=True).encode()).hexdigest()


class AdaptivePlanner:
    """Re-plans exactly at each step with the posterior predictive teacher model."""

    name = "adaptive"

    def __init__(
        self,
        problem: CollectionProblem,
        aims: NDArray[np.float64] | None = None,
        *,
        truncated: bool = True,
        objective: Objective | str = Objective.DEVIATION,
    ) -> None:
        one_dimensional(problem, self.name)
        self.problem = problem
        self.aims = aim_grid(problem.n_bins) if aims is None else np.asarray(aims, dtype=np.float64)
        self.truncated = truncated
        self.objective = Objective(objective)
        self.checksum = _checksum(
            {
                "planner": self.name,
                **problem.describe(),
                "aims": [round(float(a), 6) for a in self.aims],
                "truncated": truncated,
                "objective": self.objective.value,
            }
        )

    def posterior(self, history: Sequence[Observation]) -> TeacherPosterior:
        """The teacher posterior after ``history``."""
        posterior = TeacherPosterior(
            self.problem.n_bins, self.problem.sigma, truncated=self.truncated
        )
        posterior.update(history)
        return posterior

    def decide(self, counts: NDArray[np.int64], history: Sequence[Observation]) -> PlannerDecision:
        """The aim point that minimises the expected final e_dev under the current posterior."""
        counts = _checked(counts, self.problem)
        posterior = self.posterior(history)
        responses = posterior.predictive(self.aims)
        plan = backward_induction(
            self.problem.target - counts, responses, self.problem.horizon, self.objective
        )
        best = int(plan.actions[0][0])
        return PlannerDecision(
            aim=float(self.aims[best]),
            interval=int(np.argmax(responses[best])),
            belief=posterior.belief().as_dict(),
            expected_deviation=plan.expected_deviation,
        )

    def next_interval(self, counts: NDArray[np.int64]) -> int | None:
        """The interval the first decision aims into (no history: the prior's model)."""
        return self.decide(counts, ()).interval


class OraclePlanner:
    """The exact planner for a known teacher (bias, spread) with continuous aiming."""

    name = "oracle"

    def __init__(
        self,
        problem: CollectionProblem,
        bias: float,
        spread: float,
        aims: NDArray[np.float64] | None = None,
    ) -> None:
        one_dimensional(problem, self.name)
        self.problem = problem
        self.aims = aim_grid(problem.n_bins) if aims is None else np.asarray(aims, dtype=np.float64)
        self.responses = response_probabilities(self.aims, spread, problem.n_bins, bias=bias)
        self.plan: Induction = backward_induction(
            problem.target, self.responses, problem.horizon, Objective.DEVIATION
        )
        self.checksum = _checksum(
            {"planner": self.name, **problem.describe(), "bias": bias, "spread": spread}
        )

    def decide(self, counts: NDArray[np.int64], history: Sequence[Observation]) -> PlannerDecision:
        """The optimal aim for ``counts`` (the history adds nothing to a known teacher)."""
        counts = _checked(counts, self.problem)
        k = int(counts.sum())
        rank = int(self.plan.index.rank(counts[None, :])[0])
        best = int(self.plan.actions[k][rank])
        return PlannerDecision(
            aim=float(self.aims[best]), interval=int(np.argmax(self.responses[best]))
        )

    def next_interval(self, counts: NDArray[np.int64]) -> int | None:
        """The interval the optimal aim lands in most often."""
        return self.decide(counts, ()).interval


def _checked(counts: NDArray[np.int64], problem: CollectionProblem) -> NDArray[np.int64]:
    counts = np.asarray(counts, dtype=np.int64)
    if counts.shape != (problem.n_bins,) or np.any(counts < 0):
        raise ValueError(f"expected {problem.n_bins} non-negative counts")
    if counts.sum() >= problem.horizon:
        raise ValueError(f"all {problem.horizon} demonstrations are already collected")
    return counts
