"""The active-collection MDP (paper §III-B) as a gymnasium environment.

Observation: the counts D_t of eq. 1 (float32, one entry per interval). Action: the interval
a_t of eq. 2 (0-based). The next count vector follows eq. 3-4. Reward: eq. 5 by default
(intermediate after step k < T, final after the T-th), or ``-e_dev`` (eq. 6) at the end only
when ``reward="deviation"``. With ``grid=(N1, N2)`` the intervals are a grid's cells
(``core.grid``), row-major, the second axis' sigma_d ``second_sigma``. The episode
terminates after T demonstrations. The step itself is
:func:`demoshape.planning.transition.step` on a batch of one episode, drawing from the env's
``np_random`` (so ``reset(seed=...)`` makes an episode reproducible). Importing this module
registers the env with gymnasium as :data:`demoshape.planning.ENV_ID`.
"""

from __future__ import annotations

from typing import Any, SupportsFloat

import gymnasium as gym
import numpy as np
from numpy.typing import NDArray

from demoshape.core.reward import deviation
from demoshape.planning import ENV_ID
from demoshape.planning.problem import CollectionProblem
from demoshape.planning.transition import REWARD_KINDS, RewardKind, check_actions, step


class ActiveCollectionEnv(gym.Env[NDArray[np.float32], np.int64]):
    """Collect T demonstrations, asking the teacher for one interval at a time.

    No render modes: gymnasium's own ``metadata`` (``{"render_modes": []}``) applies.
    """

    def __init__(
        self,
        target_counts: tuple[int, ...] = (2, 2, 2, 2, 2, 2),
        sigma: float = 0.5,
        reward_kind: RewardKind = "paper",
        grid: tuple[int, int] | None = None,
        second_sigma: float | None = None,
    ) -> None:
        self.problem = CollectionProblem(tuple(target_counts), sigma, grid, second_sigma)
        if reward_kind not in REWARD_KINDS:
            raise ValueError("reward_kind must be 'paper' or 'deviation'")
        self.reward_kind = reward_kind
        n, horizon = self.problem.n_bins, self.problem.horizon
        self.observation_space = gym.spaces.Box(0.0, float(horizon), shape=(n,), dtype=np.float32)
        self.action_space = gym.spaces.Discrete(n)
        self._counts = np.zeros((1, n), dtype=np.int64)

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[NDArray[np.float32], dict[str, Any]]:
        """Start an episode with no demonstrations."""
        super().reset(seed=seed)
        self._counts = np.zeros_like(self._counts)
        return self._counts[0].astype(np.float32), {}

    def step(
        self, action: np.int64 | int
    ) -> tuple[NDArray[np.float32], SupportsFloat, bool, bool, dict[str, Any]]:
        """Ask for interval ``action``; the teacher's demonstration lands by eq. 3-4."""
        actions = np.array([int(action)], dtype=np.int64)
        check_actions(actions, self.problem.n_bins)
        if self._counts.sum() >= self.problem.horizon:
            raise RuntimeError("the episode is over; call reset()")
        moved = step(self.problem, self._counts, actions, self.np_random, self.reward_kind)
        self._counts = moved.counts
        done = bool(moved.done[0])
        info: dict[str, Any] = {"realised_interval": int(moved.realised[0])}
        if done:
            info["deviation"] = float(deviation(self._counts[0], self.problem.target))
        return self._counts[0].astype(np.float32), float(moved.rewards[0]), done, False, info


if ENV_ID not in gym.registry:
    gym.register(id=ENV_ID, entry_point="demoshape.planning.env:ActiveCollectionEnv")
