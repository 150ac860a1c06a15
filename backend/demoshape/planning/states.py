"""Indexing of count vectors (the MDP states of eq. 1) by the combinatorial number system.

A count vector n with sum k over N intervals is a composition of k; its prefix sums
p_j = n_1 + ... + n_j (j = 1..N-1) give the strictly increasing combination c_j = p_j + j - 1,
whose colexicographic rank sum_j C(c_j, j) numbers the C(k + N - 1, N - 1) vectors of sum k
densely from 0. Ranking, unranking and the ranks of all successors n + e_i are vectorised.
"""

from __future__ import annotations

from collections.abc import Callable, Hashable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from typing import Any, TypeVar, cast

import numpy as np
from numpy.typing import NDArray
from scipy.special import comb


class CountIndex:
    """Dense ranks of the count vectors of each sum k = 0..horizon over ``n_bins`` intervals."""

    def __init__(self, n_bins: int, horizon: int) -> None:
        if n_bins < 1 or horizon < 0:
            raise ValueError("need at least one interval and a non-negative horizon")
        self.n_bins = n_bins
        self.horizon = horizon
        n = np.arange(horizon + n_bins + 1)[:, None]
        j = np.arange(n_bins + 1)[None, :]
        self._binom = comb(n, j, exact=False).round().astype(np.int64)

    def layer_size(self, k: int) -> int:
        """Number of count vectors with sum k: C(k + N - 1, N - 1)."""
        return int(self._binom[k + self.n_bins - 1, self.n_bins - 1])

    def total_states(self) -> int:
        """Number of count vectors with sum 0..horizon."""
        return sum(self.layer_size(k) for k in range(self.horizon + 1))

    def _prefix_terms(self, counts: NDArray[np.int64]) -> tuple[NDArray[np.int64], ...]:
        prefixes = np.cumsum(counts[:, :-1], axis=1)
        j = np.arange(1, self.n_bins)
        here = self._binom[prefixes + j - 1, j]
        bumped = self._binom[prefixes + j, j]
        return here, bumped

    def rank(self, counts: NDArray[np.int64]) -> NDArray[np.int64]:
        """Rank of each row of ``counts`` (shape (M, N)) within its layer."""
        counts = np.asarray(counts, dtype=np.int64)
        if self.n_bins == 1:
            return np.zeros(counts.shape[0], dtype=np.int64)
        here, _ = self._prefix_terms(counts)
        return np.asarray(here.sum(axis=1), dtype=np.int64)

    def successor_ranks(self, counts: NDArray[np.int64]) -> NDArray[np.int64]:
        """Ranks in layer k + 1 of ``counts + e_i`` for every interval i: shape (M, N).

        Adding one to interval i raises the prefix sums p_j with j > i, so the rank is the
        sum of the unchanged terms for j <= i and the raised terms for j > i.
        """
        counts = np.asarray(counts, dtype=np.int64)
        m = counts.shape[0]
        if self.n_bins == 1:
            return np.zeros((m, 1), dtype=np.int64)
        here, bumped = self._prefix_terms(counts)
        kept = np.zeros((m, self.n_bins), dtype=np.int64)
        np.cumsum(here, axis=1, out=kept[:, 1:])
        raised = np.zeros((m, self.n_bins), dtype=np.int64)
        raised[:, :-1] = np.cumsum(bumped[:, ::-1], axis=1)[:, ::-1]
        return kept + raised

    def unrank(self, k: int, ranks: NDArray[np.int64]) -> NDArray[np.int64]:
        """The count vectors of sum k with the given ranks: shape (M, N)."""
        ranks = np.array(ranks, dtype=np.int64)
        m = ranks.shape[0]
        prefixes = np.empty((m, self.n_bins + 1), dtype=np.int64)
        prefixes[:, 0] = 0
        prefixes[:, self.n_bins] = k
        for j in range(self.n_bins - 1, 0, -1):
            column = self._binom[: k + self.n_bins - 1, j]
            c = np.searchsorted(column, ranks, side="right") - 1
            ranks -= column[c]
            prefixes[:, j] = c - (j - 1)
        return np.diff(prefixes, axis=1)


def index_dtype(states: int) -> type[np.signedinteger[Any]]:
    """The narrowest signed integer type that ranks ``states`` count vectors."""
    return np.int32 if states < 2**31 else np.int64


# Tables kept by the innermost open :func:`reused_tables` block, by what they were built for.
_KEPT: list[dict[Hashable, Any]] = []

_Table = TypeVar("_Table")


@contextmanager
def reused_tables() -> Iterator[None]:
    """Within this block a table is built once for what it serves and kept until its end.

    For a batch of solves (the paper's table solves 15 problems of N = 10, T = 20, five sigmas
    for each of three targets); outside it nothing is kept, so a server does not hold a table
    it no longer needs.
    """
    _KEPT.append({})
    try:
        yield
    finally:
        _KEPT.pop()


def reused(key: Hashable, build: Callable[[], _Table]) -> _Table:
    """``build()``, kept within a :func:`reused_tables` block for the next call with ``key``."""
    if not _KEPT:
        return build()
    kept = _KEPT[-1]
    if key not in kept:
        kept[key] = build()
    return cast(_Table, kept[key])


def successor_table(n_bins: int, steps: int) -> NDArray[np.signedinteger[Any]]:
    """The table of :func:`build_successor_table`, reused within a :func:`reused_tables` block."""
    return reused(("successors", n_bins, steps), lambda: build_successor_table(n_bins, steps))


def build_successor_table(n_bins: int, steps: int) -> NDArray[np.signedinteger[Any]]:
    """Ranks of n + e_i, i < N - 1, for every count vector n of sum below ``steps``: (N - 1, L).

    Column u is the vector of rank u in any layer k >= (its first N - 1 counts' sum) whose last
    count makes the sum k: in this numbering a vector keeps its rank from layer to layer, so one
    table serves every layer (layer k is columns 0..C(k + N - 1, N - 1) - 1), row i holds the
    successor's rank in layer k + 1, and n + e_{N-1} has rank u itself (no row). Built a
    combination position at a time: the d-combinations in colex order are, for each largest
    element x, the first C(x, d - 1) (d - 1)-combinations with x appended, whose successors
    gain C(x + 1, d) and whose own rank becomes a successor of the larger combinations.
    """
    if n_bins < 1 or steps < 1:
        raise ValueError("need at least one interval and one step")
    top = steps - 1
    binom = CountIndex(n_bins, steps)._binom
    dtype = index_dtype(int(binom[steps + n_bins - 1, n_bins - 1]))
    table = np.zeros((0, 1), dtype=dtype)
    for d in range(1, n_bins):
        size = int(binom[top + d, d])
        grown = np.empty((d, size), dtype=dtype)
        for x in range(d - 1, top + d):
            start, length = int(binom[x, d]), int(binom[x, d - 1])
            shift = dtype(binom[x + 1, d])
            np.add(table[:, :length], shift, out=grown[: d - 1, start : start + length])
            np.add(np.arange(length, dtype=dtype), shift, out=grown[d - 1, start : start + length])
        table = grown
    return table


@dataclass(frozen=True)
class TargetTables:
    """Per-vector distances to a target, in the numbering of :func:`successor_table`.

    ``gap[u]`` and ``overshoot[u]`` are sum_i |n_targ^i - n^i| and sum_i max(0, n^i - n_targ^i)
    over the first N - 1 intervals of vector u, ``inner_sum[u]`` their count; the last interval's
    share follows from the layer k (its count is k - inner_sum[u]).
    """

    target: NDArray[np.int64]
    gap: NDArray[np.int16]
    overshoot: NDArray[np.int16]
    inner_sum: NDArray[np.int16]

    @classmethod
    def build(cls, target: NDArray[np.int64], steps: int) -> TargetTables:
        """The tables of every vector with sum at most ``steps`` (target entries may be < 0)."""
        target = np.asarray(target, dtype=np.int64)
        empty = np.zeros(0, dtype=np.int16)
        # Per sum m, in rank order, over the intervals added so far (none: one empty vector).
        gap = [np.zeros(1, dtype=np.int16)] + [empty] * steps
        over = list(gap)
        for t in target[:-1].tolist():
            shares = range(steps + 1)
            gap = [
                np.concatenate([gap[b] + abs(t - (m - b)) for b in range(m + 1)]).astype(np.int16)
                for m in shares
            ]
            over = [
                np.concatenate([over[b] + max(0, m - b - t) for b in range(m + 1)]).astype(np.int16)
                for m in shares
            ]
        sums = np.repeat(np.arange(steps + 1, dtype=np.int16), [len(g) for g in gap])
        return cls(target, np.concatenate(gap), np.concatenate(over), sums)

    def layer_gap(self, k: int, rows: slice) -> NDArray[np.int16]:
        """sum_i |n_targ^i - n^i| of vectors ``rows`` in layer k."""
        surplus = self.inner_sum[rows] + np.int16(self.target[-1] - k)
        return np.asarray(self.gap[rows] + np.abs(surplus), dtype=np.int16)

    def layer_overshoot(self, k: int, rows: slice) -> NDArray[np.int16]:
        """sum_i max(0, n^i - n_targ^i) of vectors ``rows`` in layer k."""
        excess = np.int16(k - self.target[-1]) - self.inner_sum[rows]
        return np.asarray(self.overshoot[rows] + np.maximum(excess, 0), dtype=np.int16)
