"""PPO planner (paper §IV-A): stable-baselines3 PPO on the active-collection MDP of §III-B.

DOC-TODO
"""

from __future__ import annotations

import hashlib
import io
import json
import time
import zipfile
import zlib
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any, Literal

import gymnasium as gym
import numpy as np
from numpy.typing import NDArray

from demoshape.core.reward import deviation, reward
from demoshape.planning.problem import CollectionProblem

FORMAT = "demoshape-ppo-policy/1"
RewardKind = Literal["paper", "deviation", "shaped"]


@dataclass(frozen=True)
class PPOSettings:
    """PPO's settings; the paper states batch size, learning rate and gamma (§IV-A)."""

    batch_size: int = 64
    learning_rate: float = 3e-4
    gamma: float = 1.0
    n_envs: int = 32
    episodes_per_rollout: int = 2
    n_epochs: int = 10
    gae_lambda: float = 0.95
    ent_coef: float = 0.0
    net_arch: tuple[int, ...] = (64, 64)
    reward: RewardKind = "shaped"
    features: str = "deficit"
    torch_threads: int = 1


DEFAULT_EPISODES = 20_000


def features(
    counts: NDArray[np.int64], problem: CollectionProblem, kind: str = "deficit"
) -> NDArray[np.float32]:
    """The network input for count vectors ``counts`` (shape (M, N)): see the module doc."""
    horizon = problem.horizon
    scaled = counts / horizon
    left = 1.0 - counts.sum(axis=1, keepdims=True) / horizon
    if kind == "counts":
        return scaled.astype(np.float32)
    deficit = problem.target / horizon - scaled
    if kind == "deficit":
        return np.concatenate([scaled, deficit, left], axis=1, dtype=np.float32)
    return np.concatenate([scaled, np.maximum(deficit, 0), left], axis=1, dtype=np.float32)


def _vec_env(problem: CollectionProblem, settings: PPOSettings) -> Any:
    from stable_baselines3.common.vec_env import VecEnv

    class CollectionVecEnv(VecEnv):  # type: ignore[misc]
        """All ``n_envs`` episodes stepped at once in numpy; they run in lockstep (length T)."""

        render_mode = None

        def __init__(self) -> None:
            n, count = problem.n_bins, settings.n_envs
            width = features(np.zeros((1, n), dtype=np.int64), problem, settings.features).shape[1]
            space = gym.spaces.Box(-1.0, 1.0, shape=(width,), dtype=np.float32)
            super().__init__(count, space, gym.spaces.Discrete(n))
            self._cumulative = np.cumsum(problem.transitions, axis=1)
            self._counts = np.zeros((count, n), dtype=np.int64)
            self._rows = np.arange(count)
            self._step = 0
            self._actions = np.zeros(count, dtype=np.int64)
            self._rng = np.random.default_rng()

        def reset(self) -> NDArray[np.float32]:
            if self._seeds[0] is not None:
                self._rng = np.random.default_rng(self._seeds)
            self._reset_seeds()
            self._counts[:] = 0
            self._step = 0
            return features(self._counts, problem, settings.features)

        def step_async(self, actions: NDArray[np.int64]) -> None:
            self._actions = np.asarray(actions, dtype=np.int64).reshape(-1)

        def step_wait(self) -> tuple[Any, ...]:
            u = self._rng.random(self.num_envs)
            realised = (u[:, None] >= self._cumulative[self._actions]).sum(axis=1)
            realised = np.minimum(realised, problem.n_bins - 1)
            before = self._counts.copy()
            self._counts[self._rows, realised] += 1
            self._step += 1
            done = self._step == problem.horizon
            if settings.reward == "paper":
                rewards = reward(self._counts, problem.target, self._step)
            elif settings.reward == "deviation":
                rewards = -deviation(self._counts, problem.target) if done else np.zeros(self.num_envs)
            else:
                rewards = deviation(before, problem.target) - deviation(self._counts, problem.target)
            obs = features(self._counts, problem, settings.features)
            infos: list[dict[str, Any]] = [{} for _ in range(self.num_envs)]
            if done:
                for i, info in enumerate(infos):
                    info["terminal_observation"] = obs[i]
                obs = self.reset()
            dones = np.full(self.num_envs, done)
            return obs, rewards.astype(np.float32), dones, infos

        def close(self) -> None:
            pass

        def get_attr(self, attr_name: str, indices: Any = None) -> list[Any]:
            return [getattr(self, attr_name)] * len(list(self._get_indices(indices)))

        def set_attr(self, attr_name: str, value: Any, indices: Any = None) -> None:
            setattr(self, attr_name, value)

        def env_method(
            self, method_name: str, *args: Any, indices: Any = None, **kwargs: Any
        ) -> list[Any]:
            return [getattr(self, method_name)(*args, **kwargs)]

        def env_is_wrapped(self, wrapper_class: type, indices: Any = None) -> list[bool]:
            return [False] * len(list(self._get_indices(indices)))

    return CollectionVecEnv()


@dataclass(frozen=True)
class PPOModel:
    """A trained policy network: hidden layers with tanh, then the action logits."""

    problem: CollectionProblem
    weights: tuple[NDArray[np.float32], ...]
    biases: tuple[NDArray[np.float32], ...]
    metadata: dict[str, Any] = field(compare=False)

    def logits(self, counts: NDArray[np.int64]) -> NDArray[np.float32]:
        """The action logits for each row of ``counts``."""
        h = features(counts, self.problem, self.metadata["settings"]["features"])
        for w, b in zip(self.weights[:-1], self.biases[:-1], strict=True):
            h = np.tanh(h @ w.T + b)
        return np.asarray(h @ self.weights[-1].T + self.biases[-1], dtype=np.float32)


def train_ppo(
    problem: CollectionProblem,
    *,
    episodes: int = DEFAULT_EPISODES,
    seed: int = 0,
    progress: bool = True,
    settings: PPOSettings = PPOSettings(),  # noqa: B008
) -> PPOModel:
    """Train."""
    import stable_baselines3
    import torch
    from stable_baselines3 import PPO

    threads = torch.get_num_threads()
    torch.set_num_threads(settings.torch_threads)
    try:
        started = time.perf_counter()
        env = _vec_env(problem, settings)
        model = PPO(
            "MlpPolicy",
            env,
            learning_rate=settings.learning_rate,
            n_steps=settings.episodes_per_rollout * problem.horizon,
            batch_size=settings.batch_size,
            n_epochs=settings.n_epochs,
            gamma=settings.gamma,
            gae_lambda=settings.gae_lambda,
            ent_coef=settings.ent_coef,
            policy_kwargs={"net_arch": list(settings.net_arch)},
            seed=seed,
            device="cpu",
        )
        model.learn(total_timesteps=episodes * problem.horizon, progress_bar=progress)
        seconds = time.perf_counter() - started
    finally:
        torch.set_num_threads(threads)
    policy = model.policy
    linears = [m for m in policy.mlp_extractor.policy_net if isinstance(m, torch.nn.Linear)]
    linears.append(policy.action_net)
    weights = tuple(m.weight.detach().numpy().copy() for m in linears)
    biases = tuple(m.bias.detach().numpy().copy() for m in linears)
    meta = {
        "format": FORMAT,
        "problem": problem.describe(),
        "seed": seed,
        "episodes": episodes,
        "episodes_trained": model.num_timesteps // problem.horizon,
        "settings": asdict(settings),
        "versions": {
            "torch": torch.__version__,
            "stable_baselines3": stable_baselines3.__version__,
            "gymnasium": gym.__version__,
            "numpy": np.__version__,
        },
        "training_seconds": seconds,
    }
    return PPOModel(problem, weights, biases, meta)
