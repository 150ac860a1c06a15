"""One step of the active-collection MDP (paper §III-B, eq. 3-5) for a batch of episodes.

The gymnasium env steps a batch of one, PPO's training env a batch of ``n_envs``; both call
:func:`step`, so the dynamics and the reward exist once. The step index t of eq. 5 is the
number of demonstrations already in a row (the sum of its counts), so a batch needs no step
counter and its episodes need not be in lockstep. The teacher's draw takes one uniform number
per episode from the injected generator, in row order; the price of one code path is that the
gymnasium env pays numpy's per-call overhead on 1 x N arrays (microseconds a step).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np
from numpy.typing import NDArray

from demoshape.core.reward import deviation, final_reward, intermediate_reward
from demoshape.planning.problem import CollectionProblem

RewardKind = Literal["paper", "deviation"]
REWARD_KINDS: tuple[RewardKind, ...] = ("paper", "deviation")


@dataclass(frozen=True, eq=False)
class Transition:
    """The batch after one step: counts D_{t+1} (eq. 1), realised intervals, rewards, ends."""

    counts: NDArray[np.int64]
    realised: NDArray[np.int64]
    rewards: NDArray[np.float64]
    done: NDArray[np.bool_]


def check_actions(actions: NDArray[np.int64], n_bins: int) -> None:
    """Raise ``ValueError`` unless every action is an interval a_t of eq. 2 (0-based)."""
    if actions.size and (actions.min() < 0 or actions.max() >= n_bins):
        bad = actions[(actions < 0) | (actions >= n_bins)]
        raise ValueError(f"action {int(bad[0])} is not an interval of 0..{n_bins - 1}")


def teacher_draw(
    cumulative: NDArray[np.float64], actions: NDArray[np.int64], uniforms: NDArray[np.float64]
) -> NDArray[np.int64]:
    """The realised interval i_t^real of eq. 3-4 for each action, by inverse transform.

    ``cumulative`` holds the rows of P[a, k] (eq. 4) cumulated over k; ``uniforms`` one number
    in [0, 1) per action. The realised interval is the number of cumulative masses at or below
    the number, capped at the last interval against rounding of the last cumulative mass.
    """
    realised = (uniforms[:, None] >= cumulative[actions]).sum(axis=1)
    return np.asarray(np.minimum(realised, cumulative.shape[1] - 1), dtype=np.int64)


def add_demonstrations(counts: NDArray[np.int64], realised: NDArray[np.int64]) -> NDArray[np.int64]:
    """D_{t+1} (eq. 1): each row of ``counts`` with one more demonstration in its interval."""
    after = counts.copy()
    after[np.arange(len(after)), realised] += 1
    return after


def step_rewards(
    counts: NDArray[np.int64], done: NDArray[np.bool_], target: NDArray[np.int64], kind: RewardKind
) -> NDArray[np.float64]:
    """The reward of each row after its step.

    ``"paper"``: eq. 5, the intermediate reward while t < T, the final one at t = T.
    ``"deviation"``: -e_dev (eq. 6) at t = T and 0 before.
    """
    if kind == "paper":
        return np.where(done, final_reward(counts, target), intermediate_reward(counts, target))
    if not done.any():
        return np.zeros(len(done))
    return np.where(done, -deviation(counts, target), 0.0)


def step(
    problem: CollectionProblem,
    counts: NDArray[np.int64],
    actions: NDArray[np.int64],
    rng: np.random.Generator,
    reward_kind: RewardKind = "paper",
) -> Transition:
    """Ask each episode (row of ``counts``, M x N) for interval ``actions[m]`` (eq. 2).

    The teacher's demonstration lands by eq. 3-4 (one ``rng.random`` number per row), the
    counts gain it (eq. 1) and the reward follows eq. 5 (or -e_dev, eq. 6, at the end).
    ``counts`` is not modified. Raises ``ValueError`` for an action that is not an interval, a
    batch whose shapes disagree or an episode that already holds all T demonstrations.
    """
    if counts.ndim != 2 or counts.shape[1] != problem.n_bins or actions.shape != counts.shape[:1]:
        raise ValueError(
            f"expected M x {problem.n_bins} counts and M actions, "
            f"got {counts.shape} and {actions.shape}"
        )
    check_actions(actions, problem.n_bins)
    collected = counts.sum(axis=1)
    if collected.size and collected.max() >= problem.horizon:
        raise ValueError(f"an episode already holds all {problem.horizon} demonstrations")
    uniforms = rng.random(len(actions))
    realised = teacher_draw(problem.cumulative_transitions, actions, uniforms)
    after = add_demonstrations(counts, realised)
    done = collected + 1 == problem.horizon
    return Transition(after, realised, step_rewards(after, done, problem.target, reward_kind), done)
