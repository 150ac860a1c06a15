"""The exact planner: the optimal policy over every count vector (paper §III-B.5), its file.

The policy comes from :func:`demoshape.planning.induction.backward_induction`; it is saved to and
loaded from a checksummed file so that a server never solves on a request. The file (format 2)
holds every layer's actions in one array, two actions a byte when there are at most 16, stored
without compression: writing 20 million actions takes a fraction of a second instead of the
seconds zlib spends, for a file of 10 MB instead of about 5 MB. A file of another format is
refused (a cache rebuilds it). The checksum covers the policy, not its file: it is defined as
it was for format 1, so that a policy re-solved into the new format keeps the checksum that
protocols recorded.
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

from demoshape.planning.files import write_atomically
from demoshape.planning.induction import Objective, backward_induction
from demoshape.planning.problem import CollectionProblem
from demoshape.planning.states import CountIndex

__all__ = ["ExactPlanner", "Objective", "SolvedPolicy", "solve"]

FORMAT = "demoshape-exact-policy/2"
# The checksum's definition: the identity it hashes names the first format, whatever the file's.
_CHECKSUM_FORMAT = "demoshape-exact-policy/1"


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
        identity["format"] = _CHECKSUM_FORMAT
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
        """Write the policy to ``path`` (format 2, written atomically); returns its checksum."""
        meta = self.metadata() | {"checksum": self.checksum()}
        flat = np.concatenate(self.actions)
        packed = _packed(flat) if self.problem.n_bins <= _PACKED_ACTIONS else flat
        buffer = io.BytesIO()
        np.savez(buffer, meta=np.array(json.dumps(meta)), actions=packed)
        write_atomically(path, buffer.getvalue())
        return str(meta["checksum"])

    @classmethod
    def load(cls, path: Path) -> SolvedPolicy:
        """Read a policy written by :meth:`save`, verifying its format and checksum."""
        try:
            with np.load(path, allow_pickle=False) as data:
                meta = json.loads(str(data["meta"]))
                stored = data["actions"] if meta.get("format") == FORMAT else None
        except (OSError, ValueError, KeyError) as exc:
            raise ValueError(f"{path} is not an exact policy file: {exc}") from exc
        if stored is None:
            raise ValueError(f"{path} is not an exact policy file (format {meta.get('format')!r})")
        problem = CollectionProblem.from_description(meta["problem"])
        index = CountIndex(problem.n_bins, problem.horizon)
        sizes = [index.layer_size(k) for k in range(problem.horizon)]
        flat = _unpacked(stored, sum(sizes)) if problem.n_bins <= _PACKED_ACTIONS else stored
        if flat.shape != (sum(sizes),):
            raise ValueError(f"{path}: {flat.size} actions for {sum(sizes)} states")
        policy = cls(
            problem=problem,
            objective=Objective(meta["objective"]),
            actions=tuple(np.split(flat, np.cumsum(sizes)[:-1])),
            expected_deviation=float(meta["expected_deviation"]),
            expected_return=float(meta["expected_return"]),
            seconds=float(meta["seconds"]),
            index=index,
        )
        if policy.checksum() != meta.get("checksum"):
            raise ValueError(f"{path}: checksum mismatch, the file is damaged")
        return policy


# Up to this many actions (0..15) two share a byte in the file.
_PACKED_ACTIONS = 16


def _packed(actions: NDArray[np.integer[Any]]) -> NDArray[np.uint8]:
    """Two actions a byte: the even-indexed one in the low nibble."""
    padded = np.zeros(actions.size + actions.size % 2, dtype=np.uint8)
    padded[: actions.size] = actions
    return np.asarray(padded[0::2] | (padded[1::2] << 4), dtype=np.uint8)


def _unpacked(packed: NDArray[np.uint8], count: int) -> NDArray[np.uint8]:
    """The ``count`` actions of :func:`_packed` (a wrong length fails the caller's shape check)."""
    flat = np.empty(2 * packed.size, dtype=np.uint8)
    flat[0::2] = packed & 0x0F
    flat[1::2] = packed >> 4
    return flat[:count] if flat.size in (count, count + 1) else flat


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
