"""The per-state reference of backward induction: one column per count vector, not per class.

The package solves a layer once per shortfall class (:mod:`demoshape.planning.shortfalls`); this
is the solver it replaced, kept here as the reference the class solver is held to bit for bit
(``tests/planning/test_shortfall_classes.py``). It borrows the class solver's chooser, layer,
checks and chunk sizes, so that the two differ only in what a column stands for: a count vector
here, a class there. The price of keeping it out of the package: the tests reach into
:mod:`demoshape.planning.induction`'s private names, and a change to them must keep both solvers.

One successor table serves every layer: ranked with its last count left implicit, a count
vector keeps its rank from layer to layer, so layer k is the table's first C(k + N - 1, N - 1)
columns (248 MB of int32 for N = 10, T = 20; the class solver needs none).
"""

from __future__ import annotations

from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from demoshape.planning.induction import (
    _CHUNK,
    _TASK,
    Induction,
    Objective,
    _bound,
    _checked,
    _Chooser,
    _Layer,
    _threads,
)
from demoshape.planning.states import CountIndex


def backward_induction_by_state(
    remaining: NDArray[np.int64],
    responses: NDArray[np.float64],
    horizon: int,
    objective: Objective | str,
    workers: int | None = None,
) -> Induction:
    """:func:`~demoshape.planning.induction.backward_induction` vector by vector: the reference.

    One successor table serves every layer (:func:`successor_table`); the rows go through in
    chunks; the first row of a layer (every row when N <= 2) is solved on its own.
    """
    objective, remaining, steps = _checked(remaining, responses, objective)
    index = CountIndex(remaining.size, steps)
    targets = TargetTables.build(remaining, steps)
    chooser = _Chooser(responses, objective, _bound(remaining, steps))
    solve_rows = _row_solver(successor_table(remaining.size, steps), targets, chooser)
    action_dtype = np.uint8 if responses.shape[0] <= 256 else np.uint16

    gap = targets.layer_gap(steps, slice(0, index.layer_size(steps)))
    values = np.empty(gap.shape, dtype=np.complex128)
    values.real, values.imag = gap / (2.0 * horizon), -gap
    actions: list[NDArray[np.integer[Any]]] = [np.empty(0, dtype=action_dtype)] * steps
    threads = _threads(workers)
    with ThreadPoolExecutor(threads) as pool:
        for k in range(steps - 1, -1, -1):
            size = index.layer_size(k)
            layer = _Layer(k, values, np.empty(size, np.complex128), np.empty(size, action_dtype))
            ranges = _ranges(size, remaining.size)
            if size < 2 * _TASK or threads < 2:
                for rows in ranges:
                    solve_rows(layer, rows)
            else:
                list(pool.map(lambda rows, layer=layer: solve_rows(layer, rows), ranges))
            actions[k] = layer.chosen
            values = layer.values
    return Induction(tuple(actions), float(values[0].real), float(values[0].imag), index)


def _ranges(size: int, n_bins: int) -> list[tuple[int, int]]:
    """Row ranges of a layer: row 0 alone (and every row for N <= 2), then tasks."""
    if n_bins <= 2:
        return [(row, row + 1) for row in range(size)]
    return [(0, 1)] + [(start, min(start + _TASK, size)) for start in range(1, size, _TASK)]


def _row_solver(
    table: NDArray[np.signedinteger[Any]], targets: TargetTables, chooser: _Chooser
) -> Callable[[_Layer, tuple[int, int]], None]:
    """The function that solves rows [first, stop) of a layer, a chunk at a time."""
    n_bins = table.shape[0] + 1

    def solve_rows(layer: _Layer, bounds: tuple[int, int]) -> None:
        first, stop = bounds
        buffer = np.empty((n_bins, min(_CHUNK, stop - first)), dtype=np.complex128)
        for start in range(first, stop, _CHUNK):
            rows = slice(start, min(start + _CHUNK, stop))
            gathered = buffer[:, : rows.stop - start]
            # Indices are in range by construction: "wrap" lets take write into ``out`` directly.
            np.take(layer.next_values, table[:, rows], out=gathered[:-1], mode="wrap")
            gathered[-1] = layer.next_values[rows]
            choice = chooser.choose(gathered)
            layer.chosen[rows] = choice.actions
            layer.values.real[rows] = choice.deviation
            paper = choice.paper
            if layer.k > 0:
                paper -= targets.layer_overshoot(layer.k, rows)
            layer.values.imag[rows] = paper

    return solve_rows


def successor_table(n_bins: int, steps: int) -> NDArray[np.signedinteger[Any]]:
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
    states = int(binom[steps + n_bins - 1, n_bins - 1])
    dtype: type[np.signedinteger[Any]] = np.int32 if states < 2**31 else np.int64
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
