"""Behavioural cloning of the throwing policy (paper §IV-B.5).

An MLP from the 4-dimensional state to the 5 arm joint targets with two fully connected hidden
layers of 64 ReLU units, trained with the MSE loss by Adam (learning rate 0.001) for 300 epochs
in minibatches of 64. Inputs and outputs are standardised with the training data's mean and SD
(stored with the model), so the loss is the MSE in standardised units. Training is seeded and
runs with deterministic algorithms on one thread (for a network this small, more threads are
slower, and one thread makes the result independent of the machine's core count); the global
torch RNG state, the deterministic flag and the thread count are restored afterwards.
"""

from __future__ import annotations

import platform
import time
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from dataclasses import asdict, dataclass, field
from typing import Any

import numpy as np
import torch
from numpy.typing import ArrayLike, NDArray
from torch import nn
from tqdm import tqdm  # type: ignore[import-untyped]

from demoshape.learning.dataset import ACTION_SIZE, STATE_SIZE, Transitions

# A feature whose SD is below this (e.g. a constant) is only centred, not scaled.
_MIN_SD = 1e-8


@dataclass(frozen=True)
class BCConfig:
    """Training settings; the defaults are the paper's."""

    epochs: int = 300
    learning_rate: float = 1e-3
    batch_size: int = 64
    hidden: tuple[int, ...] = (64, 64)
    seed: int = 0

    def __post_init__(self) -> None:
        if self.epochs < 1 or self.batch_size < 1 or not self.hidden or min(self.hidden) < 1:
            raise ValueError("epochs, batch size and hidden sizes must be positive")
        if not self.learning_rate > 0:
            raise ValueError("the learning rate must be positive")


@dataclass(frozen=True, eq=False)
class Normalisation:
    """Per-feature mean and SD: ``normalise(x) = (x - mean) / sd``."""

    mean: NDArray[np.float64]
    sd: NDArray[np.float64]

    @classmethod
    def fit(cls, data: NDArray[np.float64]) -> Normalisation:
        """Mean and population SD of each column (SD 1 for constant columns)."""
        sd = data.std(axis=0)
        return cls(data.mean(axis=0), np.where(sd < _MIN_SD, 1.0, sd))

    def normalise(self, x: NDArray[np.float64]) -> NDArray[np.float64]:
        """To standardised units."""
        return (x - self.mean) / self.sd

    def denormalise(self, z: NDArray[np.float64]) -> NDArray[np.float64]:
        """Back to data units."""
        return z * self.sd + self.mean


@dataclass(frozen=True)
class BCMetadata:
    """What a trained model was trained on and how (saved with it)."""

    condition: str
    participants: tuple[int | str, ...]
    config: BCConfig
    data_checksum: str
    transitions: int
    final_loss: float
    losses: tuple[float, ...]
    training_seconds: float
    versions: dict[str, str] = field(default_factory=dict)

    def as_dict(self) -> dict[str, Any]:
        """JSON-ready fields."""
        result = asdict(self)
        result["participants"] = list(self.participants)
        result["losses"] = list(self.losses)
        result["config"]["hidden"] = list(self.config.hidden)
        return result

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> BCMetadata:
        """Inverse of :meth:`as_dict`."""
        config = dict(data["config"])
        config["hidden"] = tuple(config["hidden"])
        return cls(
            condition=str(data["condition"]),
            participants=tuple(data["participants"]),
            config=BCConfig(**config),
            data_checksum=str(data["data_checksum"]),
            transitions=int(data["transitions"]),
            final_loss=float(data["final_loss"]),
            losses=tuple(float(v) for v in data["losses"]),
            training_seconds=float(data["training_seconds"]),
            versions={str(k): str(v) for k, v in data["versions"].items()},
        )


def network(hidden: Sequence[int]) -> nn.Sequential:
    """The MLP: state (4) -> hidden ReLU layers -> arm joint targets (5)."""
    layers: list[nn.Module] = []
    width = STATE_SIZE
    for size in hidden:
        layers += [nn.Linear(width, size), nn.ReLU()]
        width = size
    layers.append(nn.Linear(width, ACTION_SIZE))
    return nn.Sequential(*layers)


@dataclass(frozen=True, eq=False)
class BCPolicy:
    """A trained policy: the network, its normalisations, the default start pose, metadata."""

    model: nn.Sequential
    states: Normalisation
    actions: Normalisation
    initial_joints: NDArray[np.float64]
    metadata: BCMetadata

    def act(self, state: ArrayLike) -> NDArray[np.float64]:
        """Arm joint targets for one state (4,) or a batch (n, 4)."""
        s = np.asarray(state, dtype=np.float64)
        z = torch.from_numpy(self.states.normalise(np.atleast_2d(s)).astype(np.float32))
        with torch.no_grad():
            out = self.model(z).numpy().astype(np.float64)
        action = self.actions.denormalise(out)
        return action[0] if s.ndim == 1 else action


def library_versions() -> dict[str, str]:
    """Versions that influence training results."""
    return {
        "python": platform.python_version(),
        "torch": torch.__version__,
        "numpy": np.__version__,
    }


@contextmanager
def _training_context(seed: int) -> Iterator[None]:
    """Seeded, deterministic, single-threaded; restores the RNG, flag and thread count."""
    deterministic = torch.are_deterministic_algorithms_enabled()
    threads = torch.get_num_threads()
    with torch.random.fork_rng(devices=[]):
        torch.manual_seed(seed)
        torch.use_deterministic_algorithms(True)
        torch.set_num_threads(1)
        try:
            yield
        finally:
            torch.use_deterministic_algorithms(deterministic)
            torch.set_num_threads(threads)


def train_bc(
    data: Transitions,
    *,
    condition: str,
    participants: Sequence[int | str],
    config: BCConfig | None = None,
    progress: bool = False,
) -> BCPolicy:
    """Train a BC policy on one condition's pool of demonstrations (§IV-B.5).

    ``final_loss`` is the mean minibatch MSE (standardised units) over the last epoch;
    ``losses`` holds that mean for every epoch.
    """
    config = config or BCConfig()
    started = time.perf_counter()
    states = Normalisation.fit(data.states)
    actions = Normalisation.fit(data.actions)
    x = torch.from_numpy(states.normalise(data.states).astype(np.float32))
    y = torch.from_numpy(actions.normalise(data.actions).astype(np.float32))
    losses: list[float] = []
    with _training_context(config.seed):
        model = network(config.hidden)
        optimiser = torch.optim.Adam(model.parameters(), lr=config.learning_rate)
        loss_fn = nn.MSELoss()
        epochs = tqdm(
            range(config.epochs), desc=f"BC {condition}", disable=not progress, leave=False
        )
        for _ in epochs:
            order = torch.randperm(len(data))
            total = 0.0
            for start in range(0, len(data), config.batch_size):
                batch = order[start : start + config.batch_size]
                optimiser.zero_grad()
                loss = loss_fn(model(x[batch]), y[batch])
                loss.backward()
                optimiser.step()
                total += loss.item() * len(batch)
            losses.append(total / len(data))
            epochs.set_postfix(loss=f"{losses[-1]:.4f}")
    model.eval()
    metadata = BCMetadata(
        condition=condition,
        participants=tuple(participants),
        config=config,
        data_checksum=data.checksum(),
        transitions=len(data),
        final_loss=losses[-1],
        losses=tuple(losses),
        training_seconds=time.perf_counter() - started,
        versions=library_versions(),
    )
    return BCPolicy(model, states, actions, data.initial_joints.copy(), metadata)
