"""Indexing of count vectors (the MDP states of eq. 1) by the combinatorial number system.

A count vector n with sum k over N intervals is a composition of k; its prefix sums
p_j = n_1 + ... + n_j (j = 1..N-1) give the strictly increasing combination c_j = p_j + j - 1,
whose colexicographic rank sum_j C(c_j, j) numbers the C(k + N - 1, N - 1) vectors of sum k
densely from 0. Ranking, unranking and the ranks of all successors n + e_i are vectorised.
"""

from __future__ import annotations

from collections.abc import Callable, Hashable, Iterator
from contextlib import contextmanager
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
