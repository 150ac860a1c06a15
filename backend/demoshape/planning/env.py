"""The active-collection MDP (paper §III-B) as a gymnasium environment.

Observation: the counts D_t of eq. 1 (float32, one entry per interval). Action: the interval
a_t of eq. 2 (0-based). The next count vector follows eq. 3-4. Reward: eq. 5 by default
(intermediate after step k < T, final after the T-th), or ``-e_dev`` (eq. 6) at the end only
when ``reward="deviation"``. The episode terminates after T demonstrations.
"""

from __future__ import annotations

from typing import Any, Literal, SupportsFloat

import gymnasium as gym
import numpy as np
from numpy.typing import NDArray

from demoshape.core.reward import deviation, reward
from demoshape.planning.problem import CollectionProblem

RewardKind = Literal["paper", "deviation"]


class ActiveCollectionEnv(gym.Env[NDArray[np.float32], np.int64]):
    """Collect T demonstrations, asking the teacher for one interval at a time."""

    metadata: dict[str, Any] = {"render_modes": []}  # noqa: RUF012 (gymnasium's convention)

    def __init__(
        self,
        target_counts: tuple[int, ...] = (2, 2, 2, 2, 2, 2),
        sigma: float = 0.5,
        reward_kind: RewardKind = "paper",
    ) -> None:
        self.problem = CollectionProblem(tuple(target_counts), sigma)
        if reward_kind not in ("paper", "deviation"):
            raise ValueError("reward_kind must be 'paper' or 'deviation'")
        self.reward_kind = reward_kind
        n, horizon = self.problem.n_bins, self.problem.horizon
        self.observation_space = gym.spaces.Box(0.0, float(horizon), shape=(n,), dtype=np.float32)
        self.action_space = gym.spaces.Discrete(n)
        self._cumulative = np.cumsum(self.problem.transitions, axis=1)
        self._counts = np.zeros(n, dtype=np.int64)
        self._step = 0

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[NDArray[np.float32], dict[str, Any]]:
        """Start an episode with no demonstrations."""
        super().reset(seed=seed)
        self._counts[:] = 0
        self._step = 0
        return self._counts.astype(np.float32), {}

    def step(
        self, action: np.int64 | int
    ) -> tuple[NDArray[np.float32], SupportsFloat, bool, bool, dict[str, Any]]:
        """Ask for interval ``action``; the teacher's demonstration lands by eq. 3-4."""
        a = int(action)
        if not 0 <= a < self.problem.n_bins:
            raise ValueError(f"action {a} is not an interval of 0..{self.problem.n_bins - 1}")
        if self._step >= self.problem.horizon:
            raise RuntimeError("the episode is over; call reset()")
        u = self.np_random.random()
        realised = min(
            int(np.searchsorted(self._cumulative[a], u, side="right")), self.problem.n_bins - 1
        )
        self._counts[realised] += 1
        self._step += 1
        done = self._step == self.problem.horizon
        info: dict[str, Any] = {"realised_interval": realised}
        if done:
            info["deviation"] = float(deviation(self._counts, self.problem.target))
        if self.reward_kind == "paper":
            r = float(reward(self._counts, self.problem.target, self._step))
        else:
            r = -info["deviation"] if done else 0.0
        return self._counts.astype(np.float32), r, done, False, info
