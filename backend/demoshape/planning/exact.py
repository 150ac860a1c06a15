"""The exact planner: the optimal policy over every count vector (paper §III-B.5), its file.

The policy comes from :func:`demoshape.planning.induction.backward_induction`; it is saved to and
loaded from a checksummed file so that a server never solves on a request.
"""

from __future__ import annotations

import hashlib
import io
import json
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from demoshape.planning.induction import Objective, backward_induction
from demoshape.planning.problem import CollectionProblem
from demoshape.planning.states import CountIndex

__all__ = ["ExactPlanner", "Objective", "SolvedPolicy", "solve"]

FORMAT = "demoshape-exact-policy/1"


@dataclass(frozen=True)
class SolvedPolicy:
    """An optimal policy: the interval to ask for at every count vector of sum 0..T-1."""

    problem: CollectionProblem
    objective: Objective
    actions: tuple[NDArray[np.integer[Any]], ...]
    expected_deviation: float
    expected_return: float
    seconds: float
    index: CountIndex = field(repr=False, compare=False)

    @property
    def states(self) -> int:
        """Number of count vectors the solver visited (sums 0..T)."""
        return self.index.total_states()

    def metadata(self) -> dict[str, Any]:
        """JSON-ready description of the policy (without the checksum)."""
        return {
            "format": FORMAT,
            "problem": self.problem.describe(),
            "objective": self.objective.value,
            "expected_deviation": self.expected_deviation,
            "expected_return": self.expected_return,
            "states": self.states,
            "seconds": self.seconds,
        }

    def checksum(self) -> str:
        """sha256 over the metadata's identity and every action."""
        digest = hashlib.sha256()
        identity = {k: v for k, v in self.metadata().items() if k != "seconds"}
        digest.update(json.dumps(identity, sort_keys=True).encode())
        for layer in self.actions:
            digest.update(np.ascontiguousarray(layer).tobytes())
        return digest.hexdigest()

    def action(self, counts: NDArray[np.int64]) -> int:
        """The optimal interval (0-based) to ask for, given the counts collected so far."""
        counts = np.asarray(counts, dtype=np.int64)
        if counts.shape != (self.problem.n_bins,):
            raise ValueError(f"expected {self.problem.n_bins} counts, got shape {counts.shape}")
        if np.any(counts < 0):
            raise ValueError("counts must not be negative")
        k = int(counts.sum())
        if k >= self.problem.horizon:
            raise ValueError(f"all {self.problem.horizon} demonstrations are already collected")
        rank = int(self.index.rank(counts[None, :])[0])
        return int(self.actions[k][rank])

    def save(self, path: Path) -> str:
        """Write the policy to ``path`` (compressed npz); returns its checksum."""
        meta = self.metadata() | {"checksum": self.checksum()}
        arrays = {f"layer_{k:04d}": layer for k, layer in enumerate(self.actions)}
        buffer = io.BytesIO()
        np.savez_compressed(buffer, meta=np.array(json.dumps(meta)), **arrays)  # type: ignore[arg-type]
        path.parent.mkdir(parents=True, exist_ok=True, mode=0o700)
        tmp = path.with_name(path.name + ".tmp")
        tmp.write_bytes(buffer.getvalue())
        tmp.replace(path)
        return str(meta["checksum"])

    @classmethod
    def load(cls, path: Path) -> SolvedPolicy:
        """Read a policy written by :meth:`save`, verifying its format and checksum."""
        try:
            with np.load(path, allow_pickle=False) as data:
                meta = json.loads(str(data["meta"]))
                layers = sorted(name for name in data.files if name.startswith("layer_"))
                actions = tuple(data[name] for name in layers)
        except (OSError, ValueError, KeyError) as exc:
            raise ValueError(f"{path} is not an exact policy file: {exc}") from exc
        if meta.get("format") != FORMAT:
            raise ValueError(f"{path} is not an exact policy file (format {meta.get('format')!r})")
        spec = meta["problem"]
        problem = CollectionProblem.from_description(spec)
        policy = cls(
            problem=problem,
            objective=Objective(meta["objective"]),
            actions=actions,
            expected_deviation=float(meta["expected_deviation"]),
            expected_return=float(meta["expected_return"]),
            seconds=float(meta["seconds"]),
            index=CountIndex(problem.n_bins, problem.horizon),
        )
        if policy.checksum() != meta.get("checksum"):
            raise ValueError(f"{path}: checksum mismatch, the file is damaged")
        return policy


def solve(problem: CollectionProblem, objective: Objective | str) -> SolvedPolicy:
    """The optimal policy of ``problem`` over all count vectors (see :func:`backward_induction`)."""
    started = time.perf_counter()
    result = backward_induction(problem.target, problem.transitions, problem.horizon, objective)
    return SolvedPolicy(
        problem=problem,
        objective=Objective(objective),
        actions=result.actions,
        expected_deviation=result.expected_deviation,
        expected_return=result.expected_return,
        seconds=time.perf_counter() - started,
        index=result.index,
    )


class ExactPlanner:
    """The :class:`Planner` that follows a solved optimal policy."""

    name = "exact"

    def __init__(self, policy: SolvedPolicy) -> None:
        self.policy = policy
        self.checksum = policy.checksum()

    @classmethod
    def from_file(cls, path: Path) -> ExactPlanner:
        """Load a policy file written by :meth:`SolvedPolicy.save`."""
        return cls(SolvedPolicy.load(path))

    def next_interval(self, counts: NDArray[np.int64]) -> int | None:
        """The optimal interval for ``counts``."""
        return self.policy.action(counts)
