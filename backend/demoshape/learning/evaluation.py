"""Landing error of BC policies on the paper's two test sets (§IV-B.5, §V-B.2, figure 6b).

"overall": 18 target distances spread evenly over [0.3 m, 2.0 m]; "unseen": 19 over
[1.55 m, 2.0 m], beyond the valid landing range of the demonstrations. Each target is rolled
out closed loop (:func:`demoshape.learning.policy_rollout.rollout`); a ``land`` callable (the
simulation) throws the trajectory and returns the landing distance x_real. The landing error
is e_dist = |x_targ - x_real|; natural vs active is a paired t-test over the targets.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from demoshape.analysis.stats import Comparison, Summary, paired, summarise
from demoshape.learning.bc import BCPolicy
from demoshape.learning.policy_rollout import ForwardKinematics, rollout

TEST_SETS: dict[str, NDArray[np.float64]] = {
    "overall": np.linspace(0.3, 2.0, 18),
    "unseen": np.linspace(1.55, 2.0, 19),
}

LandingFunction = Callable[[NDArray[np.float64]], float]
"""Throws a 30 x 5 arm joint trajectory and returns the landing distance along x (m)."""


@dataclass(frozen=True, eq=False)
class TestSetResult:
    """Landings and landing errors of each condition's policy on one test set."""

    name: str
    targets: NDArray[np.float64]
    landings: dict[str, NDArray[np.float64]]
    errors: dict[str, NDArray[np.float64]]

    def summaries(self) -> dict[str, Summary]:
        """Mean and population SD of e_dist per condition."""
        return {c: summarise(e) for c, e in self.errors.items()}

    def comparison(self) -> Comparison | None:
        """Paired t-test natural - active over the targets, when both were evaluated."""
        if not {"natural", "active"} <= set(self.errors):
            return None
        return paired(self.errors["natural"], self.errors["active"])

    def as_dict(self) -> dict[str, Any]:
        """JSON-ready fields."""
        comparison = self.comparison()
        return {
            "name": self.name,
            "targets": self.targets.tolist(),
            "landings": {c: v.tolist() for c, v in self.landings.items()},
            "errors": {c: v.tolist() for c, v in self.errors.items()},
            "summaries": {c: s.as_dict() for c, s in self.summaries().items()},
            "comparison": None if comparison is None else comparison.as_dict(),
        }


def landings(
    policy: BCPolicy, targets: NDArray[np.float64], fk: ForwardKinematics, land: LandingFunction
) -> NDArray[np.float64]:
    """x_real for each target: roll the policy out and throw the trajectory."""
    return np.array([float(land(rollout(policy, float(x), fk))) for x in targets])


def evaluate(
    policies: Mapping[str, BCPolicy],
    fk: ForwardKinematics,
    land: LandingFunction,
    test_sets: Mapping[str, NDArray[np.float64]] = TEST_SETS,
) -> list[TestSetResult]:
    """e_dist of every condition's policy on every test set (§V-B.2)."""
    results = []
    for name, targets in test_sets.items():
        x_targ = np.asarray(targets, dtype=np.float64)
        real = {c: landings(p, x_targ, fk, land) for c, p in policies.items()}
        errors = {c: np.abs(x_targ - x) for c, x in real.items()}
        results.append(TestSetResult(name, x_targ, real, errors))
    return results
