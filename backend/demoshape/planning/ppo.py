"""PPO planner (paper §IV-A): stable-baselines3 PPO on the active-collection MDP of §III-B.

The paper states PPO with a minibatch of 64, a learning rate of 3e-4, gamma = 1 and 4000
training episodes; its other settings are unstated. Measured on N = 10, T = 20, sigma_d = 0.5
with a uniform target (docs/benchmarks.md, "PPO training"), SB3's PPO with only those settings
(one env, n_steps 2048, counts / T as observation, eq. 5 reward) ends 4000 episodes at 1.86x
the exact optimum's expected e_dev. The choices here:

* observation: counts / T, the remaining deficit max(0, n_targ - n) / T of every interval and
  the fraction of steps left: the state of eq. 1 made explicit for the network;
* reward: -e_dev (eq. 6) at the end of the episode, the quantity the planner is judged by
  (eq. 5, ``reward="paper"``, is an option: 1.05-1.07x at the default budget, seeds 0-1);
* 128 episodes stepped at once by a numpy-vectorised SB3 ``VecEnv`` (lockstep: every episode
  lasts T steps), one episode per env per rollout (n_steps = T, 128 T samples per update,
  ten epochs of minibatches of 64); SB3's other defaults (64x64 tanh MLP, GAE lambda 0.95,
  clip 0.2, no entropy bonus); one torch thread (two took 2.7x as long, other jobs running).
* DEFAULT_EPISODES = 20,000: 1.02-1.06x the exact optimum over seeds 0-4 (mean 1.04x), in
  about two minutes of training on this 2-core machine (the paper's 4000 episodes: 1.13x).

The saved model is the actor alone (numpy arrays and JSON metadata in one npz), so loading and
querying need neither torch nor SB3; a query is the deterministic policy, the argmax of the
action logits (tens of microseconds).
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
from typing import TYPE_CHECKING, Any

import gymnasium as gym
import numpy as np
from numpy.typing import NDArray

from demoshape.core.reward import deviation, reward
from demoshape.planning.env import RewardKind
from demoshape.planning.problem import CollectionProblem

if TYPE_CHECKING:
    from stable_baselines3.common.policies import ActorCriticPolicy
    from stable_baselines3.common.vec_env import VecEnv

FORMAT = "demoshape-ppo-policy/1"
DEFAULT_EPISODES = 20_000


@dataclass(frozen=True)
class PPOSettings:
    """PPO's settings: the paper's batch size, learning rate and gamma (§IV-A), then ours."""

    batch_size: int = 64
    learning_rate: float = 3e-4
    gamma: float = 1.0
    n_envs: int = 128
    episodes_per_rollout: int = 1
    n_epochs: int = 10
    net_arch: tuple[int, ...] = (64, 64)
    reward: RewardKind = "deviation"
    torch_threads: int = 1


def features(counts: NDArray[np.int64], problem: CollectionProblem) -> NDArray[np.float32]:
    """The network's input for the states ``counts`` (M x N): counts, deficit, steps left."""
    horizon = problem.horizon
    deficit = np.maximum(problem.target - counts, 0)
    left = horizon - counts.sum(axis=1, keepdims=True)
    return np.concatenate([counts, deficit, left], axis=1, dtype=np.float32) / np.float32(horizon)


def _vec_env(problem: CollectionProblem, settings: PPOSettings) -> VecEnv:
    """The MDP of §III-B for ``n_envs`` episodes at once; all of them last T steps."""
    from stable_baselines3.common.vec_env import VecEnv

    class CollectionVecEnv(VecEnv):
        render_mode = None

        def __init__(self) -> None:
            n, width = problem.n_bins, 2 * problem.n_bins + 1
            space = gym.spaces.Box(0.0, 1.0, shape=(width,), dtype=np.float32)
            super().__init__(settings.n_envs, space, gym.spaces.Discrete(n))
            self._cumulative = np.cumsum(problem.transitions, axis=1)
            self._counts = np.zeros((self.num_envs, n), dtype=np.int64)
            self._actions = np.zeros(self.num_envs, dtype=np.int64)
            self._step = 0
            self._rng = np.random.default_rng()

        def reset(self) -> NDArray[np.float32]:
            seed = self._seeds[0]
            if seed is not None:
                self._rng = np.random.default_rng(seed)
            self._reset_seeds()
            self._counts[:] = 0
            self._step = 0
            return features(self._counts, problem)

        def step_async(self, actions: NDArray[np.int64]) -> None:
            self._actions = np.asarray(actions, dtype=np.int64).reshape(-1)

        def step_wait(self) -> tuple[Any, NDArray[np.float32], NDArray[np.bool_], list[Any]]:
            # The realised interval of eq. 3-4, drawn by inverting each row's cumulative mass.
            u = self._rng.random((self.num_envs, 1))
            realised = (u >= self._cumulative[self._actions]).sum(axis=1)
            realised = np.minimum(realised, problem.n_bins - 1)
            self._counts[np.arange(self.num_envs), realised] += 1
            self._step += 1
            done = self._step == problem.horizon
            if settings.reward == "paper":
                rewards = reward(self._counts, problem.target, self._step)
            else:
                final = -deviation(self._counts, problem.target)
                rewards = final if done else np.zeros_like(final)
            obs = features(self._counts, problem)
            infos: list[dict[str, Any]] = [{} for _ in range(self.num_envs)]
            if done:
                for info, last in zip(infos, obs, strict=True):
                    info["terminal_observation"] = last
                obs = self.reset()
            dones = np.full(self.num_envs, done)
            return obs, rewards.astype(np.float32), dones, infos

        def close(self) -> None:
            pass

        def get_attr(self, attr_name: str, indices: Any = None) -> list[Any]:
            return [getattr(self, attr_name) for _ in self._get_indices(indices)]

        def set_attr(self, attr_name: str, value: Any, indices: Any = None) -> None:
            setattr(self, attr_name, value)

        def env_method(
            self, method_name: str, *args: Any, indices: Any = None, **kwargs: Any
        ) -> list[Any]:
            method = getattr(self, method_name)
            return [method(*args, **kwargs) for _ in self._get_indices(indices)]

        def env_is_wrapped(self, wrapper_class: type[Any], indices: Any = None) -> list[bool]:
            return [False for _ in self._get_indices(indices)]

    return CollectionVecEnv()


def _actor_layers(
    policy: ActorCriticPolicy,
) -> list[tuple[NDArray[np.float32], NDArray[np.float32]]]:
    """(weight, bias) of the policy MLP's linear layers and of the action head, in order."""
    import torch

    linears = [m for m in policy.mlp_extractor.policy_net if isinstance(m, torch.nn.Linear)]
    head = policy.action_net
    if not isinstance(head, torch.nn.Linear):
        raise TypeError(f"expected a linear action head, got {type(head).__name__}")
    linears.append(head)
    return [(m.weight.detach().numpy().copy(), m.bias.detach().numpy().copy()) for m in linears]


@dataclass(frozen=True)
class PPOModel:
    """A trained actor: tanh hidden layers, then the logits of the N actions (eq. 2)."""

    problem: CollectionProblem
    layers: tuple[tuple[NDArray[np.float32], NDArray[np.float32]], ...]
    metadata: dict[str, Any] = field(compare=False)

    def logits(self, counts: NDArray[np.int64]) -> NDArray[np.float32]:
        """The action logits at each state (row) of ``counts``."""
        h = features(counts, self.problem)
        for w, b in self.layers[:-1]:
            h = np.tanh(h @ w.T + b)
        w, b = self.layers[-1]
        return np.asarray(h @ w.T + b, dtype=np.float32)

    def checksum(self) -> str:
        """sha256 over the metadata (except the measured training time) and every weight."""
        digest = hashlib.sha256()
        identity = {k: v for k, v in self.metadata.items() if k != "training_seconds"}
        digest.update(json.dumps(identity, sort_keys=True).encode())
        for w, b in self.layers:
            digest.update(np.ascontiguousarray(w).tobytes())
            digest.update(np.ascontiguousarray(b).tobytes())
        return digest.hexdigest()

    def save(self, path: Path) -> str:
        """Write the model to ``path`` (compressed npz with its metadata); returns the checksum."""
        checksum = self.checksum()
        meta = json.dumps(self.metadata | {"checksum": checksum})
        arrays: dict[str, NDArray[np.float32]] = {}
        for i, (w, b) in enumerate(self.layers):
            arrays[f"weight_{i:02d}"], arrays[f"bias_{i:02d}"] = w, b
        buffer = io.BytesIO()
        np.savez_compressed(buffer, meta=np.array(meta), **arrays)  # type: ignore[arg-type]
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_name(path.name + ".tmp")
        tmp.write_bytes(buffer.getvalue())
        tmp.replace(path)
        return checksum

    @classmethod
    def load(cls, path: Path) -> PPOModel:
        """Read a model written by :meth:`save`, verifying its format and checksum."""
        try:
            with np.load(path, allow_pickle=False) as data:
                meta = json.loads(str(data["meta"]))
                count = sum(name.startswith("weight_") for name in data.files)
                layers = tuple(
                    (data[f"weight_{i:02d}"], data[f"bias_{i:02d}"]) for i in range(count)
                )
        except (OSError, ValueError, KeyError, EOFError, zipfile.BadZipFile, zlib.error) as exc:
            raise ValueError(f"{path} is not a PPO model file: {exc}") from exc
        if not isinstance(meta, dict) or meta.get("format") != FORMAT:
            raise ValueError(f"{path} is not a PPO model file (format {FORMAT} expected)")
        checksum = meta.pop("checksum", None)
        try:
            spec = meta["problem"]
            problem = CollectionProblem(tuple(spec["target_counts"]), float(spec["sigma"]))
        except (KeyError, TypeError, ValueError) as exc:
            raise ValueError(f"{path}: the problem in the metadata is invalid: {exc}") from exc
        model = cls(problem, layers, meta)
        if model.checksum() != checksum:
            raise ValueError(f"{path}: checksum mismatch, the file is damaged")
        return model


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
    import stable_baselines3
    import torch
    from stable_baselines3 import PPO

    if episodes < 1:
        raise ValueError("the training budget must be at least one episode")
    settings = settings or PPOSettings()
    threads = torch.get_num_threads()
    torch.set_num_threads(settings.torch_threads)
    try:
        started = time.perf_counter()
        model = PPO(
            "MlpPolicy",
            _vec_env(problem, settings),
            learning_rate=settings.learning_rate,
            n_steps=settings.episodes_per_rollout * problem.horizon,
            batch_size=settings.batch_size,
            n_epochs=settings.n_epochs,
            gamma=settings.gamma,
            policy_kwargs={"net_arch": list(settings.net_arch)},
            seed=seed,
            device="cpu",
        )
        per_rollout = settings.n_envs * settings.episodes_per_rollout
        whole = -(-episodes // per_rollout) * per_rollout  # the bar then ends at 100 %
        model.learn(total_timesteps=whole * problem.horizon, progress_bar=progress)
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
    return PPOModel(problem, tuple(_actor_layers(model.policy)), meta)


class PPOPlanner:
    """The :class:`Planner` that follows a trained PPO policy deterministically (argmax)."""

    name = "ppo"

    def __init__(self, model: PPOModel) -> None:
        self.model = model
        self.problem = model.problem
        self.checksum = model.checksum()

    @classmethod
    def from_file(cls, path: Path) -> PPOPlanner:
        """Load a model file written by :meth:`PPOModel.save`."""
        return cls(PPOModel.load(path))

    def next_interval(self, counts: NDArray[np.int64]) -> int | None:
        """The interval with the largest action logit at the state ``counts``."""
        state = np.asarray(counts)
        if state.shape != (self.problem.n_bins,):
            raise ValueError(f"expected {self.problem.n_bins} counts, got shape {state.shape}")
        if np.any(state < 0) or np.any(state != np.round(state)):
            raise ValueError("counts must be non-negative integers")
        if state.sum() >= self.problem.horizon:
            raise ValueError(f"all {self.problem.horizon} demonstrations are already collected")
        return int(np.argmax(self.model.logits(state[None, :].astype(np.int64))[0]))
