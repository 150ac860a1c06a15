"""Backward induction over count vectors (paper §III-B.5), for the exact and adaptive planners.

The design and its trade-offs: ``docs/design/planning-induction.md``.
"""

from __future__ import annotations

import os
from concurrent.futures import Future, ThreadPoolExecutor
from dataclasses import dataclass
from enum import StrEnum
from typing import Any

import numpy as np
from numpy.typing import NDArray

from demoshape.planning.shortfalls import Shortfalls
from demoshape.planning.states import CountIndex, reused

# Columns per product: at this size the temporaries stay in cache and OpenBLAS on one thread.
_CHUNK = 4096
# Columns per thread task; a layer smaller than two tasks is solved on the calling thread.
_TASK = 16 * _CHUNK
# Values that agree to this many decimals count as a tie, broken toward the lower action, so
# the policy does not depend on rounding noise of the platform's BLAS.
_TIE_DECIMALS = 12


class Objective(StrEnum):
    """What backward induction optimises."""

    DEVIATION = "deviation"
    PAPER = "paper"


@dataclass(frozen=True)
class Induction:
    """The chosen action (a row of the response matrix) at every state of sum 0..r-1."""

    actions: tuple[NDArray[np.integer[Any]], ...]
    expected_deviation: float
    expected_return: float
    index: CountIndex


@dataclass(frozen=True)
class _Layer:
    """One step of the induction: layer k's values and actions from layer k + 1's values.

    Values are complex: the real part is W for e_dev, the imaginary part for eq. 5, so that one
    gather fetches both and one product over their interleaved floats gives both. They are
    indexed by shortfall code (by rank in the per-state reference of the tests).
    """

    k: int
    next_values: NDArray[np.complex128]
    values: NDArray[np.complex128]
    chosen: NDArray[np.integer[Any]]


@dataclass(frozen=True)
class _Choice:
    """Per column: the chosen action and both objectives' Q of that action."""

    actions: NDArray[np.int64]
    deviation: NDArray[np.float64]
    paper: NDArray[np.float64]


class _Chooser:
    """The optimal action of each column of successor values (shape (N, c), complex).

    The choice is argmin over a of round(Q[a], 12) (argmax for eq. 5), the lowest a on ties,
    found as the minimum of the key rint(+-Q[a] * 1e12) * A + a: rounding to 12 decimals is that
    rint divided by 1e12, a monotone map that keeps ties and order. The key is a float while it
    is an exact integer (values of at most 2^53 / (1e12 A)), else an int64.
    """

    def __init__(self, responses: NDArray[np.float64], objective: Objective, bound: float) -> None:
        self.n_actions = responses.shape[0]
        self._p = np.ascontiguousarray(responses)
        self._p_transposed = np.ascontiguousarray(responses.T)
        self._scale = 10.0**_TIE_DECIMALS * (1.0 if objective is Objective.DEVIATION else -1.0)
        self._part = 0 if objective is Objective.DEVIATION else 1
        exact = bound * abs(self._scale) * self.n_actions < 2.0**53
        self._key_type = np.float64 if exact else np.int64
        self._offsets = np.arange(self.n_actions, dtype=self._key_type)[:, None]

    def _products(self, gathered: NDArray[np.complex128]) -> NDArray[np.float64]:
        """Q of both objectives, interleaved: shape (A, 2c)."""
        pairs = gathered.view(np.float64)
        if gathered.shape[1] > 1:
            return np.asarray(self._p @ pairs)
        # One column: the vector-matrix product of the row-by-row formulation (another BLAS path).
        single = np.empty((self.n_actions, 2))
        for column in range(2):
            single[:, column] = (pairs[:, column][None, :] @ self._p_transposed)[0]
        return single

    def choose(self, gathered: NDArray[np.complex128]) -> _Choice:
        """The choice of every column of ``gathered``."""
        q = self._products(gathered)
        size = gathered.shape[1]
        keys: NDArray[Any] = np.rint(q[:, self._part :: 2] * self._scale).astype(
            self._key_type, copy=False
        )
        keys *= self.n_actions
        keys += self._offsets
        best = (keys.min(axis=0) % self.n_actions).astype(np.int64)
        flat = best * (2 * size) + 2 * np.arange(size, dtype=np.int64)
        return _Choice(best, np.take(q, flat), np.take(q, flat + 1))


def backward_induction(
    remaining: NDArray[np.int64],
    responses: NDArray[np.float64],
    horizon: int,
    objective: Objective | str,
    workers: int | None = None,
) -> Induction:
    """V_j(m) = opt_a sum_i P[a, i] W_{j+1}(m + e_i) over the r = sum(remaining) steps left.

    ``remaining`` is n_targ minus the counts so far, ``responses`` the A x N matrix P[a, i]
    and ``horizon`` the episode's T (the scale of eq. 6). For ``deviation``, W_r is e_dev and
    W_j = V_j. For ``paper``, W_j(m) = r_j(m) + V_j(m) with r_j of eq. 5 (intermediate before the
    last step, final after it) and W_r = r_r. ``workers`` threads share each large layer
    (default: the machine's cores, at most 2).
    """
    objective, remaining, steps = _checked(remaining, responses, objective)
    key = ("shortfalls", *remaining.tolist())
    shortfalls = reused(key, lambda: Shortfalls.build(remaining, steps))
    classes = _Classes.build(shortfalls, _Chooser(responses, objective, _bound(remaining, steps)))
    action_dtype = np.uint8 if responses.shape[0] <= 256 else np.uint16
    values = classes.terminal_values(horizon)
    first = complex(values[classes.first_code(steps)])
    threads = _threads(workers)
    # With two threads, each layer's vectors get their actions while the next layer is solved.
    handed: list[tuple[Future[NDArray[np.integer[Any]]], int | None]] = []
    with ThreadPoolExecutor(threads) as pool:
        for k in range(steps - 1, -1, -1):
            size = shortfalls.size
            layer = _Layer(k, values, np.empty(size, np.complex128), np.zeros(size, action_dtype))
            classes.solve_layer(layer, pool if threads > 1 else None)
            first_action = None
            if classes.alone:
                first = complex(layer.values[classes.first_code(k)])
            else:
                first, first_action = classes.first_vector(layer, first)
            handed.append(
                (_handed_out(shortfalls, layer, pool if threads > 1 else None), first_action)
            )
            values = layer.values
        actions = [future.result() for future, _ in reversed(handed)]
    for layer_actions, (_, first_action) in zip(actions, reversed(handed), strict=True):
        if first_action is not None:
            layer_actions[0] = first_action
    index = CountIndex(remaining.size, steps)
    return Induction(tuple(actions), first.real, first.imag, index)


def _handed_out(
    shortfalls: Shortfalls, layer: _Layer, pool: ThreadPoolExecutor | None
) -> Future[NDArray[np.integer[Any]]]:
    """The actions of layer k's vectors, from the pool or (without one) already at hand."""
    if pool is not None:
        return pool.submit(shortfalls.by_vector, layer.k, layer.chosen)
    done: Future[NDArray[np.integer[Any]]] = Future()
    done.set_result(shortfalls.by_vector(layer.k, layer.chosen))
    return done


@dataclass(frozen=True)
class _Classes:
    """What solving a layer's shortfall classes takes beside the layer's values."""

    shortfalls: Shortfalls
    chooser: _Chooser
    digits: NDArray[np.int64]
    successors: NDArray[np.int64]
    lacking: NDArray[np.int64]
    alone: bool

    @classmethod
    def build(cls, shortfalls: Shortfalls, chooser: _Chooser) -> _Classes:
        """The successor codes and total shortfall of every code."""
        digits = shortfalls.digits()
        successors = shortfalls.successor_codes(digits)
        return cls(shortfalls, chooser, digits, successors, digits.sum(axis=0), len(digits) <= 2)

    def terminal_values(self, horizon: int) -> NDArray[np.complex128]:
        """W_r of every code: its gap sum_i |n_targ^i - n^i| is twice its total shortfall."""
        gap = 2 * self.lacking
        values = np.empty(gap.shape, dtype=np.complex128)
        values.real, values.imag = gap / (2.0 * horizon), -gap
        return values

    def first_code(self, k: int) -> int:
        """The code of layer k's first vector, all of its k demonstrations in the last interval."""
        first = np.zeros((1, self.successors.shape[0]), dtype=np.int64)
        first[0, -1] = k
        return int(self.shortfalls.code_of(first)[0])

    def solve_layer(self, layer: _Layer, pool: ThreadPoolExecutor | None) -> None:
        """Values and actions of layer k's classes, on the pool's threads if it is large."""
        members = self.shortfalls.reachable(layer.k, self.digits)
        tasks = [members[start : start + _TASK] for start in range(0, members.size, _TASK)]
        if len(tasks) < 2 or pool is None:
            for task in tasks:
                self.solve(layer, task)
        else:
            list(pool.map(lambda task: self.solve(layer, task), tasks))

    def solve(self, layer: _Layer, members: NDArray[np.int64]) -> None:
        """Values and actions of the classes ``members`` of ``layer``, a chunk at a time."""
        for start in range(0, members.size, _CHUNK):
            chunk = members[start : start + _CHUNK]
            gathered = np.take(layer.next_values, np.take(self.successors, chunk, axis=1))
            if self.alone:
                choices = [self.chooser.choose(gathered[:, [j]]) for j in range(chunk.size)]
                for j, choice in enumerate(choices):
                    self._store(layer, chunk[j : j + 1], choice)
            elif chunk.size == 1:
                self._store(layer, chunk, self.chooser.choose(np.repeat(gathered, 2, axis=1)))
            else:
                self._store(layer, chunk, self.chooser.choose(gathered))

    def _store(self, layer: _Layer, chunk: NDArray[np.int64], choice: _Choice) -> None:
        size = chunk.size
        layer.chosen[chunk] = choice.actions[:size]
        layer.values.real[chunk] = choice.deviation[:size]
        paper = choice.paper[:size]
        if layer.k > 0:
            # sum_i max(0, n^i - n_targ^i): the total shortfall less the r - k demonstrations left.
            paper = paper - (self.lacking[chunk] - (self.shortfalls.steps - layer.k))
        layer.values.imag[chunk] = paper

    def first_vector(self, layer: _Layer, first_next: complex) -> tuple[complex, int]:
        """Value and action of layer k's first vector, solved on its own from its successors.

        Its last successor is layer k + 1's first vector, solved on its own too (``first_next``).
        """
        n_bins, k = self.successors.shape[0], layer.k
        successors = np.zeros((n_bins - 1, n_bins), dtype=np.int64)
        successors[:, -1] = k
        successors[:, :-1] = np.eye(n_bins - 1, dtype=np.int64)
        gathered = np.empty((n_bins, 1), dtype=np.complex128)
        gathered[:-1, 0] = layer.next_values[self.shortfalls.code_of(successors)]
        gathered[-1, 0] = first_next
        choice = self.chooser.choose(gathered)
        paper = choice.paper[:1]
        if k > 0:
            paper = paper - (self.lacking[self.first_code(k)] - (self.shortfalls.steps - k))
        return complex(choice.deviation[0], paper[0]), int(choice.actions[0])


def _checked(
    remaining: NDArray[np.int64], responses: NDArray[np.float64], objective: Objective | str
) -> tuple[Objective, NDArray[np.int64], int]:
    """The objective, the remaining counts as int64 and their sum, or ``ValueError``."""
    objective = Objective(objective)
    remaining = np.asarray(remaining, dtype=np.int64)
    steps = int(remaining.sum())
    if steps < 1:
        raise ValueError("no demonstrations are left to plan for")
    if responses.ndim != 2 or responses.shape[1] != remaining.size:
        raise ValueError(f"responses must have {remaining.size} columns, got {responses.shape}")
    return objective, remaining, steps


def _threads(workers: int | None) -> int:
    """The threads to use: ``workers``, or the machine's cores, at most 2; at least 1."""
    return max(1, min(2, os.cpu_count() or 1) if workers is None else workers)


def _bound(target: NDArray[np.int64], steps: int) -> float:
    """An upper bound on |W| of either objective: the largest final gap and every overshoot."""
    gap = float(np.abs(target).sum()) + steps
    return gap + steps * steps
