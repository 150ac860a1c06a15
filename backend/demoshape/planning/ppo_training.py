"""PPO training (paper §IV-A): stable-baselines3 PPO on the active-collection MDP of §III-B.

The design and its trade-offs: ``docs/design/planning-ppo_training.md``.
"""

from __future__ import annotations

import time
from dataclasses import asdict, dataclass
from typing import Any

import gymnasium as gym
import numpy as np
import stable_baselines3
import torch
from numpy.typing import NDArray
from stable_baselines3.common.vec_env import VecEnv

from demoshape.planning.ppo import FORMAT, PPOModel, features
from demoshape.planning.ppo_selection import BestRecentPolicy
from demoshape.planning.ppo_update import LeanPPO, actor_layers
from demoshape.planning.problem import CollectionProblem
from demoshape.planning.transition import RewardKind, step

DEFAULT_EPISODES = 60_000


@dataclass(frozen=True)
class PPOSettings:
    """PPO's settings (reasons in the module docstring); the paper's are ``PAPER_SETTINGS``."""

    batch_size: int = 1024
    learning_rate: float = 1e-3
    gamma: float = 1.0
    n_envs: int = 1024
    episodes_per_rollout: int = 1
    n_epochs: int = 4
    net_arch: tuple[int, ...] = (64, 64)
    reward: RewardKind = "deviation"
    torch_threads: int = 1
    select_fraction: float = 0.25
    select_episodes: int = 5000


# The paper's minibatch 64 and learning rate 3e-4 (gamma 1), with the previous defaults
# otherwise (128 envs, 10 epochs, the final update's policy kept), for the previous default
# budget: ``train-ppo --paper-settings``.
PAPER_SETTINGS = PPOSettings(
    batch_size=64, learning_rate=3e-4, n_envs=128, n_epochs=10, select_fraction=0.0
)
PAPER_SETTINGS_EPISODES = 20_000


class CollectionVecEnv(VecEnv):
    """The MDP of §III-B (eq. 3-5 by :func:`transition.step`) for ``n_envs`` episodes at once.

    Every episode lasts T steps, so they all end together and are reset together; the teacher's
    draws come from one generator, reseeded by ``seed()`` at the next ``reset()``.
    """

    render_mode = None

    def __init__(
        self, problem: CollectionProblem, n_envs: int, reward_kind: RewardKind = "deviation"
    ) -> None:
        n, width = problem.n_bins, 2 * problem.n_bins + 1
        space = gym.spaces.Box(0.0, 1.0, shape=(width,), dtype=np.float32)
        super().__init__(n_envs, space, gym.spaces.Discrete(n))
        self.problem = problem
        self.reward_kind = reward_kind
        self._counts = np.zeros((n_envs, n), dtype=np.int64)
        self._actions = np.zeros(n_envs, dtype=np.int64)
        self._rng = np.random.default_rng()

    def reset(self) -> NDArray[np.float32]:
        """Start every episode with no demonstrations; the observation is :func:`features`."""
        seed = self._seeds[0]
        if seed is not None:
            self._rng = np.random.default_rng(seed)
        self._reset_seeds()
        self._counts = np.zeros_like(self._counts)
        return features(self._counts, self.problem)

    def step_async(self, actions: NDArray[np.int64]) -> None:
        """Take the interval a_t (eq. 2) of every episode for the next :meth:`step_wait`."""
        self._actions = np.asarray(actions, dtype=np.int64).reshape(-1)

    def step_wait(self) -> tuple[Any, NDArray[np.float32], NDArray[np.bool_], list[Any]]:
        """One step of eq. 3-5 for every episode; at the T-th, SB3's terminal observation."""
        moved = step(self.problem, self._counts, self._actions, self._rng, self.reward_kind)
        self._counts = moved.counts
        obs = features(self._counts, self.problem)
        infos: list[dict[str, Any]] = [{} for _ in range(self.num_envs)]
        if moved.done.all():
            for info, last in zip(infos, obs, strict=True):
                info["terminal_observation"] = last
            obs = self.reset()
        return obs, moved.rewards.astype(np.float32), moved.done, infos

    def close(self) -> None:
        """Nothing to release."""

    def get_attr(self, attr_name: str, indices: Any = None) -> list[Any]:
        """The attribute, once per selected episode (they share it)."""
        return [getattr(self, attr_name) for _ in self._get_indices(indices)]

    def set_attr(self, attr_name: str, value: Any, indices: Any = None) -> None:
        """Set the attribute for all episodes (they share it)."""
        setattr(self, attr_name, value)

    def env_method(
        self, method_name: str, *args: Any, indices: Any = None, **kwargs: Any
    ) -> list[Any]:
        """Call the method once per selected episode."""
        method = getattr(self, method_name)
        return [method(*args, **kwargs) for _ in self._get_indices(indices)]

    def env_is_wrapped(self, wrapper_class: type[Any], indices: Any = None) -> list[bool]:
        """No episode is wrapped."""
        return [False for _ in self._get_indices(indices)]


def _learn(
    problem: CollectionProblem, episodes: int, seed: int, progress: bool, settings: PPOSettings
) -> tuple[LeanPPO, BestRecentPolicy]:
    """SB3's PPO trained on :class:`CollectionVecEnv` for whole rollouts reaching the budget."""
    model = LeanPPO(
        "MlpPolicy",
        CollectionVecEnv(problem, settings.n_envs, settings.reward),
        learning_rate=settings.learning_rate,
        n_steps=settings.episodes_per_rollout * problem.horizon,
        batch_size=settings.batch_size,
        n_epochs=settings.n_epochs,
        gamma=settings.gamma,
        policy_kwargs={
            "net_arch": list(settings.net_arch),
            "optimizer_kwargs": {"eps": 1e-5, "fused": True},  # SB3's eps, one fused kernel
        },
        seed=seed,
        device="cpu",
    )
    per_rollout = settings.n_envs * settings.episodes_per_rollout
    updates = -(-episodes // per_rollout)  # whole rollouts: the bar then ends at 100 %
    selection = BestRecentPolicy(
        problem, updates, settings.select_fraction, settings.select_episodes, seed
    )
    model.learn(
        total_timesteps=updates * per_rollout * problem.horizon,
        progress_bar=progress,
        callback=selection,
    )
    return model, selection


def train_ppo(
    problem: CollectionProblem,
    *,
    episodes: int = DEFAULT_EPISODES,
    seed: int = 0,
    progress: bool = True,
    settings: PPOSettings | None = None,
) -> PPOModel:
    """Train the collection policy pi* with PPO (§IV-A) for at least ``episodes`` episodes.

    Training runs whole rollouts, so it stops at the first multiple of ``n_envs *
    episodes_per_rollout`` episodes that reaches the budget (``episodes_trained``).
    ``progress`` shows SB3's progress bar.
    """
    if episodes < 1:
        raise ValueError("the training budget must be at least one episode")
    settings = settings or PPOSettings()
    threads = torch.get_num_threads()
    torch.set_num_threads(settings.torch_threads)
    try:
        started = time.perf_counter()
        model, selection = _learn(problem, episodes, seed, progress, settings)
        seconds = time.perf_counter() - started
    finally:
        torch.set_num_threads(threads)
    meta = {
        "format": FORMAT,
        "problem": problem.describe(),
        "seed": seed,
        "episodes": episodes,
        "episodes_trained": model.num_timesteps // problem.horizon,
        "settings": asdict(settings) | {"net_arch": list(settings.net_arch)},
        "versions": {
            "torch": torch.__version__,
            "stable_baselines3": stable_baselines3.__version__,
            "gymnasium": gym.__version__,
            "numpy": np.__version__,
        },
        "training_seconds": seconds,
    }
    if selection.best is None:
        return PPOModel(problem, tuple(actor_layers(model.policy)), meta)
    score, update, layers = selection.best
    meta["selected"] = {"update": update, "of": selection.updates, "mean_deviation": score}
    return PPOModel(problem, tuple(layers), meta)
