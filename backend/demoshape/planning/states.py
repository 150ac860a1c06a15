"""Indexing of count vectors (the MDP states of eq. 1) by the combinatorial number system.

A count vector n with sum k over N intervals is a composition of k; its prefix sums
p_j = n_1 + ... + n_j (j = 1..N-1) give the strictly increasing combination c_j = p_j + j - 1,
whose colexicographic rank sum_j C(c_j, j) numbers the C(k + N - 1, N - 1) vectors of sum k
densely from 0. Ranking, unranking and the ranks of all successors n + e_i are vectorised.
"""

from __future__ import annotations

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


class LayerBlocks:
    """Per-state data of every layer of an N-interval problem, laid out for backward induction.

    The count vectors of sum k, in rank order, fall into blocks m = 0..k: block m holds the
    vectors whose first N - 1 counts sum to m (the last count is k - m), ranks starting at
    C(m + N - 2, N - 1), its rows in the rank order of the (N - 1)-interval vectors of sum m.
    This class keeps, for the N - 1 first intervals and every m, the rows' L1 gap to the target,
    their overshoot above it, and the rank offsets of their successors; all are built by
    concatenating the tables of one interval fewer, so nothing is ranked or unranked one by one.
    """

    def __init__(self, target: NDArray[np.int64]) -> None:
        self.target = np.asarray(target, dtype=np.int64)
        self.n_bins = int(self.target.size)
        self.horizon = int(self.target.sum())
        self.index = CountIndex(self.n_bins, self.horizon)
        self._gap, self._overshoot, self._offsets = self._inner_tables()

    def _inner_tables(
        self,
    ) -> tuple[list[NDArray[np.int16]], list[NDArray[np.int16]], list[NDArray[np.int32]]]:
        horizon = self.horizon
        empty = np.zeros(0, dtype=np.int16)
        # Zero intervals: one (empty) vector of sum 0, none of larger sums.
        gap = [np.zeros(1, dtype=np.int16)] + [empty] * horizon
        overshoot = list(gap)
        offsets = [np.zeros((1, 0), dtype=np.int32)] + [np.zeros((0, 0), dtype=np.int32)] * horizon
        binom = self.index._binom
        for n in range(self.n_bins - 1):
            t = int(self.target[n])
            new_gap, new_over, new_offsets = [], [], []
            for m in range(horizon + 1):
                blocks = range(m + 1)
                new_gap.append(
                    np.concatenate([gap[b] + abs(t - (m - b)) for b in blocks]).astype(np.int16)
                )
                new_over.append(
                    np.concatenate([overshoot[b] + max(0, m - b - t) for b in blocks]).astype(
                        np.int16
                    )
                )
                width = n + 1
                parts = []
                for b in blocks:
                    part = np.zeros((offsets[b].shape[0], width), dtype=np.int32)
                    if n > 0:
                        part[:, :n] = offsets[b] + binom[b + n - 1, n - 1]
                    parts.append(part)
                new_offsets.append(np.concatenate(parts))
            gap, overshoot, offsets = new_gap, new_over, new_offsets
        return gap, overshoot, offsets

    def blocks(self, k: int) -> range:
        """The block numbers m of layer k."""
        return range(k + 1)

    def block_start(self, m: int) -> int:
        """Rank of the first vector of block m (the same in every layer that has it)."""
        n = self.n_bins
        return int(self.index._binom[m + n - 2, n - 1]) if n > 1 else 0

    def block_size(self, m: int) -> int:
        """Number of vectors in block m."""
        return int(self._gap[m].shape[0])

    def gap(self, k: int, m: int) -> NDArray[np.int64]:
        """sum_i |n_targ^i - n^i| of each vector of block m in layer k."""
        last = abs(int(self.target[-1]) - (k - m))
        return self._gap[m].astype(np.int64) + last

    def overshoot(self, k: int, m: int) -> NDArray[np.int64]:
        """sum_i max(0, n^i - n_targ^i) of each vector of block m in layer k."""
        last = max(0, (k - m) - int(self.target[-1]))
        return self._overshoot[m].astype(np.int64) + last

    def successor_ranks(self, m: int) -> NDArray[np.int64]:
        """Ranks in layer k + 1 of each vector of block m plus e_i, shape (size, N).

        Adding to the last interval keeps the rank; adding to interval i < N - 1 moves the
        vector to block m + 1, shifted by C(m + N - 2, N - 2) plus its inner offset.
        """
        n = self.n_bins
        size = self.block_size(m)
        own = self.block_start(m) + np.arange(size, dtype=np.int64)
        ranks = np.repeat(own[:, None], n, axis=1)
        if n > 1:
            ranks[:, :-1] += self._offsets[m] + int(self.index._binom[m + n - 2, n - 2])
        return ranks
