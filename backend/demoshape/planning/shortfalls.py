"""Count vectors grouped by what each interval still lacks: the exact solver's classes.

Within a layer k (k demonstrations collected of r), the future of a count vector n depends on it
only through its shortfalls s_i = max(n_targ^i - n^i, 0): an interval at or over its target adds
one to the final gap with every further demonstration whatever its excess, and the total excess
is sum_i s_i - (r - k). Backward induction therefore needs one value per shortfall vector and
layer, not one per count vector: at most 3^10 = 59,049 a layer for the paper's N = 10, T = 20,
against up to 6.9 million count vectors. A shortfall vector is numbered by its mixed-radix code
sum_i s_i * stride_i (the radix of interval i is max(n_targ^i, 0) + 1). The price is the code of
every vector's first N - 1 intervals kept in memory (one intp each, 55 MB for N = 10, T = 20)
and one pass over every vector of a layer to hand it its class's action.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray


@dataclass(frozen=True)
class Shortfalls:
    """The shortfall codes of the count vectors of sum below ``steps``, by block.

    ``inner_code[u]`` is the code's share of the first N - 1 intervals of vector u in the
    numbering of :class:`demoshape.planning.states.CountIndex` (a vector keeps its rank from
    layer to layer, its last count making up the layer's sum); the vectors whose first N - 1
    counts sum to b are the block ``block_starts[b]:block_starts[b + 1]``, so within a layer the
    last interval's share of the code is the same for a whole block.
    """

    target: NDArray[np.int64]
    steps: int
    strides: NDArray[np.int64]
    size: int
    inner_code: NDArray[np.intp]
    block_starts: NDArray[np.int64]

    @classmethod
    def build(cls, target: NDArray[np.int64], steps: int) -> Shortfalls:
        """The codes for ``steps`` demonstrations towards ``target`` (entries may be < 0)."""
        target = np.asarray(target, dtype=np.int64)
        radix = np.maximum(target, 0) + 1
        strides = np.cumprod(np.concatenate([[1], radix[:-1]])).astype(np.int64)
        top = steps - 1
        empty = np.zeros(0, dtype=np.intp)
        # Per sum m of the intervals added so far, their codes in rank order (none: one vector).
        codes = [np.zeros(1, dtype=np.intp)] + [empty] * top
        for t, stride in zip(target[:-1].tolist(), strides[:-1].tolist(), strict=True):
            codes = [
                np.concatenate([codes[b] + max(t - (m - b), 0) * stride for b in range(m + 1)])
                for m in range(top + 1)
            ]
        starts = np.cumsum([0] + [len(c) for c in codes]).astype(np.int64)
        size = math.prod(int(r) for r in radix)
        return cls(target, steps, strides, size, np.concatenate(codes), starts)

    def by_vector(self, k: int, per_code: NDArray[Any]) -> NDArray[Any]:
        """``per_code[code]`` for every count vector of sum k (k < steps), in rank order."""
        out = np.empty(int(self.block_starts[k + 1]), dtype=per_code.dtype)
        last, stride = int(self.target[-1]), int(self.strides[-1])
        for inner in range(k + 1):
            block = slice(int(self.block_starts[inner]), int(self.block_starts[inner + 1]))
            # The last interval holds k - inner: its shortfall is the same for the whole block.
            share = max(last - (k - inner), 0) * stride
            # In range by construction: "wrap" lets take write into ``out`` directly.
            np.take(per_code[share:], self.inner_code[block], out=out[block], mode="wrap")
        return out

    def code_of(self, counts: NDArray[np.int64]) -> NDArray[np.int64]:
        """The code of each row of ``counts`` (shape (M, N))."""
        lacking = np.maximum(self.target - np.asarray(counts, dtype=np.int64), 0)
        return np.asarray(lacking @ self.strides, dtype=np.int64)

    def digits(self) -> NDArray[np.int64]:
        """The shortfall of every interval (rows) for every code (columns): shape (N, size)."""
        radix = np.maximum(self.target, 0) + 1
        codes = np.arange(self.size, dtype=np.int64)
        return np.asarray((codes[None, :] // self.strides[:, None]) % radix[:, None])

    def successor_codes(self, digits: NDArray[np.int64]) -> NDArray[np.int64]:
        """The code after one more demonstration in interval i (rows) for every code (columns)."""
        codes = np.arange(self.size, dtype=np.int64)
        return np.asarray(codes[None, :] - self.strides[:, None] * (digits > 0))

    def reachable(self, k: int, digits: NDArray[np.int64]) -> NDArray[np.int64]:
        """The codes of layer k's count vectors, ascending, from ``digits`` (:meth:`digits`).

        The intervals that lack something hold n_targ^i - s_i, the others at least
        max(n_targ^i, 0): a code is reached when that least total is k, or below k with an
        interval lacking nothing to take the rest.
        """
        least = int(np.maximum(self.target, 0).sum()) - digits.sum(axis=0)
        spare = (digits == 0).any(axis=0)
        return np.flatnonzero((least == k) | ((least < k) & spare))
