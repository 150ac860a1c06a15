"""The optimal collection policy by backward induction over every count vector (paper §III-B.5).

Two objectives:

* ``deviation``: minimise the expected final e_dev (eq. 6);
* ``paper``: maximise the expected return of eq. 5 with gamma = 1, the intermediate reward after
  each demonstration k < T and the final one after the T-th.

Both expected values are computed for the solved policy in the same pass, exactly, from the
value function. States are visited layer by layer (sum of counts k = T - 1 down to 0) in chunks,
so memory stays bounded by two layers of values and one chunk of work.
"""

from __future__ import annotations

import hashlib
import io
import json
import time
from collections.abc import Iterator
from dataclasses import dataclass, field
from enum import StrEnum
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from demoshape.planning.problem import CollectionProblem
from demoshape.planning.states import CountIndex, LayerBlocks

FORMAT = "demoshape-exact-policy/1"
_CHUNK = 1 << 18
# Values that agree to this many decimals count as a tie, broken toward the lower interval,
# so the policy does not depend on rounding noise of the platform's BLAS.
_TIE_DECIMALS = 12


class Objective(StrEnum):
    """What the exact solver optimises."""

    DEVIATION = "deviation"
    PAPER = "paper"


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
        path.parent.mkdir(parents=True, exist_ok=True)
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
        problem = CollectionProblem(tuple(spec["target_counts"]), float(spec["sigma"]))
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
    """Backward induction: V_k(s) = opt_a sum_j P[a, j] W_{k+1}(s + e_j) (eq. 3-6).

    For ``deviation``, W_T is e_dev (eq. 6) and W_k = V_k. For ``paper``, W_k(s) = r_k(s) +
    V_k(s) with r_k of eq. 5 (intermediate for k < T, final for k = T) and V_T = 0.
    """
    objective = Objective(objective)
    started = time.perf_counter()
    horizon = problem.horizon
    p_transposed = np.ascontiguousarray(problem.transitions.T)
    layers = LayerBlocks(problem.target)
    index = layers.index
    action_dtype = np.uint8 if problem.n_bins <= 256 else np.uint16

    dev_next = np.empty(index.layer_size(horizon))
    ret_next = np.empty_like(dev_next)
    for m in layers.blocks(horizon):
        rows = slice(layers.block_start(m), layers.block_start(m) + layers.block_size(m))
        gap = layers.gap(horizon, m)
        dev_next[rows] = gap / (2.0 * horizon)
        ret_next[rows] = -gap

    actions: list[NDArray[np.integer[Any]]] = [np.empty(0, dtype=action_dtype)] * horizon
    for k in range(horizon - 1, -1, -1):
        size = index.layer_size(k)
        dev_here = np.empty(size)
        ret_here = np.empty(size)
        chosen: NDArray[np.integer[Any]] = np.empty(size, dtype=action_dtype)
        for m in layers.blocks(k):
            for start, successors in _chunks(layers, m):
                rows = slice(start, start + successors.shape[0])
                q_dev = dev_next[successors] @ p_transposed
                q_ret = ret_next[successors] @ p_transposed
                if objective is Objective.DEVIATION:
                    best = np.argmin(np.round(q_dev, _TIE_DECIMALS), axis=1)
                else:
                    best = np.argmax(np.round(q_ret, _TIE_DECIMALS), axis=1)
                chosen[rows] = best
                dev_here[rows] = np.take_along_axis(q_dev, best[:, None], axis=1)[:, 0]
                ret_here[rows] = np.take_along_axis(q_ret, best[:, None], axis=1)[:, 0]
            if k > 0:
                block = slice(layers.block_start(m), layers.block_start(m) + layers.block_size(m))
                ret_here[block] -= layers.overshoot(k, m)
        actions[k] = chosen
        dev_next, ret_next = dev_here, ret_here

    return SolvedPolicy(
        problem=problem,
        objective=objective,
        actions=tuple(actions),
        expected_deviation=float(dev_next[0]),
        expected_return=float(ret_next[0]),
        seconds=time.perf_counter() - started,
        index=index,
    )


def _chunks(layers: LayerBlocks, m: int) -> Iterator[tuple[int, NDArray[np.int64]]]:
    """Block m's successor ranks in pieces of at most ``_CHUNK`` rows, with their first rank."""
    ranks = layers.successor_ranks(m)
    first = layers.block_start(m)
    for offset in range(0, ranks.shape[0], _CHUNK):
        yield first + offset, ranks[offset : offset + _CHUNK]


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
