"""The paper's BC evaluation played on a robot (§V-B.2): order, trajectories, errors.

The paper's BC evaluation played on a robot (§V-B.2): the trial order, the trajectories
played, and the landing errors as the paper's table.

Every target of the test set is thrown once by each condition's policy. The order is drawn
per task from a seeded permutation of (target, condition) pairs, so the experimenter who
types the landings cannot tell the conditions apart by their place in the sequence, and a
resumed evaluation, which replays the stored order, is the same experiment. The table is
computed over the targets where every condition's throw was measured: a skipped throw drops
its target from every condition, so the means and the paired t-test describe the same
targets (the price: one lost throw costs the other condition's throw of that target too).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from itertools import product
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from demoshape.core.trajectory import TRAJECTORY_JOINTS
from demoshape.learning.bc import BCPolicy
from demoshape.learning.evaluation import TEST_SETS, TestSetResult
from demoshape.learning.policy_rollout import rollout
from demoshape.sim.kinematics import hand_positions
from demoshape.sim.urdf import joint_specs

TARGET_RANGE_M = (0.05, 5.0)
"""Target distances a targets file may give (the paper's lie within [0.3, 2.0] m)."""
MAX_TARGETS = 200


@dataclass(frozen=True)
class PlannedTrial:
    """One throw to make: a task's policy of ``condition`` aimed at ``target_m``."""

    task: str
    condition: str
    target_m: float


@dataclass(frozen=True)
class TrialOutcome:
    """A planned throw and what the experimenter typed: a landing (m) or None (skipped)."""

    trial: PlannedTrial
    landing_m: float | None


def hand_position(q: NDArray[np.float64]) -> NDArray[np.float64]:
    """The right hand's (x, y, z) in FRAME_ROBOT for five arm joint values (the BC state)."""
    return np.asarray(hand_positions(q)[0], dtype=np.float64)


def paper_targets(name: str) -> tuple[float, ...]:
    """The paper's targets of test set ``name`` ("overall" or "unseen")."""
    if name not in TEST_SETS:
        raise ValueError(f"the paper's test sets are {' and '.join(TEST_SETS)}, not {name!r}")
    return tuple(float(x) for x in TEST_SETS[name])


def checked_targets(values: Sequence[float], source: str) -> tuple[float, ...]:
    """Targets read from ``source``: 2 to 200 distinct finite distances in the target range."""
    low, high = TARGET_RANGE_M
    if not 2 <= len(values) <= MAX_TARGETS:
        raise ValueError(f"{source}: give 2 to {MAX_TARGETS} targets, not {len(values)}")
    for number, value in enumerate(values, start=1):
        if not (math.isfinite(value) and low <= value <= high):
            raise ValueError(
                f"{source}: target {number} ({value!r}) is not a distance in [{low}, {high}] m"
            )
    if len(set(values)) != len(values):
        raise ValueError(f"{source}: a target appears twice")
    return tuple(float(v) for v in values)


def trial_order(
    tasks: Sequence[str], conditions: Sequence[str], targets: Sequence[float], seed: int
) -> tuple[PlannedTrial, ...]:
    """Every (target, condition) pair of each task once, tasks in the given order, the pairs
    of a task in an order drawn from ``seed``."""
    rng = np.random.default_rng(seed)
    order: list[PlannedTrial] = []
    for task in tasks:
        pairs = list(product(targets, conditions))
        order.extend(
            PlannedTrial(task, pairs[k][1], float(pairs[k][0])) for k in rng.permutation(len(pairs))
        )
    return tuple(order)


@dataclass(frozen=True, eq=False)
class PlayedThrow:
    """The (30, 6) trajectory the robot plays, and by how much the policy's rollout went
    beyond a joint limit before it was clipped to the limits (rad, 0 when it did not)."""

    joints: NDArray[np.float64]
    beyond_limits_rad: float


def joint_limits() -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Lower and upper limits of the six trajectory joints (the URDF's, as the robot's)."""
    specs = joint_specs()
    return (
        np.array([specs[j].lower for j in TRAJECTORY_JOINTS]),
        np.array([specs[j].upper for j in TRAJECTORY_JOINTS]),
    )


def played_throw(policy: BCPolicy, target_m: float, hand_opening: float) -> PlayedThrow:
    """The policy's closed-loop rollout for ``target_m`` (five arm joints) with the hand
    held at ``hand_opening`` (RHand), clipped to the joint limits: a robot cannot go beyond
    them (NAOqi clamps a command that does), so the clipped trajectory is what is thrown."""
    arm = rollout(policy, float(target_m), hand_position)
    joints = np.hstack([arm, np.full((len(arm), 1), float(hand_opening))])
    lower, upper = joint_limits()
    clipped = np.clip(joints, lower, upper)
    return PlayedThrow(clipped, float(np.max(np.abs(joints - clipped))))


def _table(task: str, name: str, outcomes: Sequence[TrialOutcome]) -> dict[str, Any]:
    conditions = sorted({o.trial.condition for o in outcomes})
    landing: dict[tuple[float, str], float] = {}
    for o in outcomes:
        if o.landing_m is not None:
            landing[(o.trial.target_m, o.trial.condition)] = o.landing_m
    targets = sorted({o.trial.target_m for o in outcomes})
    complete = [x for x in targets if all((x, c) in landing for c in conditions)]
    x_targ = np.array(complete, dtype=np.float64)
    real = {c: np.array([landing[(x, c)] for x in complete]) for c in conditions}
    errors = {c: np.abs(x_targ - v) for c, v in real.items()}
    result = TestSetResult(name, x_targ, real, errors)
    if len(complete) >= 2:
        row = result.as_dict()
    else:  # too few pairs for a test: the rows, and summaries only of what there is
        row = {
            "name": name,
            "targets": complete,
            "landings": {c: v.tolist() for c, v in real.items()},
            "errors": {c: v.tolist() for c, v in errors.items()},
            "summaries": {c: s.as_dict() for c, s in result.summaries().items()}
            if complete
            else {},
            "comparison": None,
        }
    row["task"] = task
    row["skipped"] = sum(o.landing_m is None for o in outcomes)
    row["dropped_targets"] = [x for x in targets if x not in complete]
    return row


def analyse(name: str, outcomes: Sequence[TrialOutcome]) -> dict[str, dict[str, Any]]:
    """Per task the paper's table over the complete targets: e_dist M (SD) per condition,
    the paired t-test natural - active with Cohen's d (``comparison``), and which throws
    were skipped and which targets that dropped."""
    tasks: dict[str, list[TrialOutcome]] = {}
    for o in outcomes:
        tasks.setdefault(o.trial.task, []).append(o)
    return {task: _table(task, name, rows) for task, rows in tasks.items()}


def policies_by_task(
    policies: Mapping[tuple[str, str], BCPolicy],
) -> dict[str, dict[str, BCPolicy]]:
    """The policies grouped by task, then condition."""
    grouped: dict[str, dict[str, BCPolicy]] = {}
    for (task, condition), policy in sorted(policies.items()):
        grouped.setdefault(task, {})[condition] = policy
    return grouped


def as_rows(joints: ArrayLike) -> list[list[float]]:
    """A trajectory as JSON-ready rows."""
    return [[float(v) for v in row] for row in np.asarray(joints, dtype=np.float64)]
