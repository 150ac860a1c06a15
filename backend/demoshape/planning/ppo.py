"""The PPO planner at run time (paper §IV-A): a trained actor in numpy, and its model file.

The model file holds the actor alone (numpy arrays and JSON metadata in one compressed npz,
with a sha256 checksum), so loading and querying need neither torch nor stable-baselines3: the
study server imports this module, never the training code (``planning.ppo_training``). A query
is the deterministic policy, the argmax of the action logits (tens of microseconds). The price:
the forward pass of SB3's MLP policy is written out again here (tanh hidden layers, a linear
head), and the features the network was trained on are defined here for both sides; a test
checks the numpy actor against the SB3 policy.
"""

from __future__ import annotations

import hashlib
import io
import json
import zipfile
import zlib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from demoshape.planning.files import write_atomically
from demoshape.planning.problem import CollectionProblem

FORMAT = "demoshape-ppo-policy/1"


def features(counts: NDArray[np.int64], problem: CollectionProblem) -> NDArray[np.float32]:
    """The network's input for the states ``counts`` (M x N): counts, deficit, steps left."""
    horizon = problem.horizon
    deficit = np.maximum(problem.target - counts, 0)
    left = horizon - counts.sum(axis=1, keepdims=True)
    return np.concatenate([counts, deficit, left], axis=1, dtype=np.float32) / np.float32(horizon)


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
        write_atomically(path, buffer.getvalue(), folder_mode=0o777)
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
            problem = CollectionProblem.from_description(spec)
        except (KeyError, TypeError, ValueError) as exc:
            raise ValueError(f"{path}: the problem in the metadata is invalid: {exc}") from exc
        model = cls(problem, layers, meta)
        if model.checksum() != checksum:
            raise ValueError(f"{path}: checksum mismatch, the file is damaged")
        return model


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
