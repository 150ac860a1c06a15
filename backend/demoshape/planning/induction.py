"""Backward induction over count vectors (paper §III-B.5), for the exact and adaptive planners.

Two objectives:

* ``deviation``: minimise the expected final e_dev (eq. 6);
* ``paper``: maximise the expected return of eq. 5 with gamma = 1, the intermediate reward after
  each demonstration k < T and the final one after the T-th.

Both expected values are computed for the chosen policy in the same pass, exactly, from the
value function. The actions are the rows of a response matrix P[a, k] = P(i_real = k | a): the N
interval centres of eq. 3-4 for the paper's planner, or a grid of aim points for continuous
aiming. Planning can start from counts already collected: the target is then what is still
missing (an interval already over its target has a negative entry).

Layer by layer, one successor table serves every layer (:func:`successor_table`), and the rows
go through in chunks small enough for the CPU cache and the BLAS's single-thread path, on
threads that release the GIL in numpy. The price is the table in memory (N - 1 int32 per state
of layer T - 1, 248 MB for N = 10, T = 20) beside two layers of values. Each Q value is the same
BLAS dot product over the N successors as in the block-by-block solver this one replaced, so the
chosen actions are its actions whatever the chunking; a 1-row product takes another BLAS path,
so the first row of a layer (and every row of a problem of at most two intervals, one row a
block there) is computed on its own, as it was.
"""

from __future__ import annotations

import os
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from enum import StrEnum
from typing import Any

import numpy as np
from numpy.typing import NDArray

from demoshape.planning.states import CountIndex, TargetTables, successor_table

# Rows per product: at this size the temporaries stay in cache and OpenBLAS stays on one thread.
_CHUNK = 4096
# Rows per thread task; a layer smaller than two tasks is solved on the calling thread.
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

    A layer's values are complex: the real part is W for e_dev, the imaginary part for eq. 5,
    so that one gather fetches both and one product over their interleaved floats gives both.
    """

    k: int
    next_values: NDArray[np.complex128]
    values: NDArray[np.complex128]
    chosen: NDArray[np.integer[Any]]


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
    objective = Objective(objective)
    remaining = np.asarray(remaining, dtype=np.int64)
    steps = int(remaining.sum())
    if steps < 1:
        raise ValueError("no demonstrations are left to plan for")
    if responses.ndim != 2 or responses.shape[1] != remaining.size:
        raise ValueError(f"responses must have {remaining.size} columns, got {responses.shape}")
    index = CountIndex(remaining.size, steps)
    targets = TargetTables.build(remaining, steps)
    solve_rows = _row_solver(successor_table(remaining.size, steps), targets, responses, objective)
    action_dtype = np.uint8 if responses.shape[0] <= 256 else np.uint16

    gap = targets.layer_gap(steps, slice(0, index.layer_size(steps)))
    values = np.empty(gap.shape, dtype=np.complex128)
    values.real, values.imag = gap / (2.0 * horizon), -gap
    actions: list[NDArray[np.integer[Any]]] = [np.empty(0, dtype=action_dtype)] * steps
    threads = min(2, os.cpu_count() or 1) if workers is None else workers
    with ThreadPoolExecutor(max(1, threads)) as pool:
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
    table: NDArray[np.signedinteger[Any]],
    targets: TargetTables,
    responses: NDArray[np.float64],
    objective: Objective,
) -> Callable[[_Layer, tuple[int, int]], None]:
    """The function that solves rows [first, stop) of a layer, a chunk at a time.

    The choice is argmin over a of round(Q[a], 12) (argmax for eq. 5), the lowest a on ties,
    found as the minimum of the key rint(+-Q[a] * 1e12) * A + a: rounding to 12 decimals is that
    rint divided by 1e12, a monotone map that keeps ties and order. The key is a float while it
    is an exact integer (values of at most 2^53 / (1e12 A)), else an int64.
    """
    n_actions, n_bins = responses.shape
    p = np.ascontiguousarray(responses)
    p_transposed = np.ascontiguousarray(responses.T)
    scale = 10.0**_TIE_DECIMALS * (1.0 if objective is Objective.DEVIATION else -1.0)
    part = 0 if objective is Objective.DEVIATION else 1
    exact = _value_bound(targets) * abs(scale) * n_actions < 2.0**53
    key_type = np.float64 if exact else np.int64
    offsets = np.arange(n_actions, dtype=key_type)[:, None]
    ramp = 2 * np.arange(_CHUNK, dtype=np.int64)

    def products(gathered: NDArray[np.complex128]) -> NDArray[np.float64]:
        """Q of both objectives, interleaved: shape (A, 2c)."""
        pairs = gathered.view(np.float64)
        if gathered.shape[1] > 1:
            return np.asarray(p @ pairs)
        # One row: the vector-matrix product of the row-by-row formulation (another BLAS path).
        single = np.empty((n_actions, 2))
        for column in range(2):
            single[:, column] = (pairs[:, column][None, :] @ p_transposed)[0]
        return single

    def solve_rows(layer: _Layer, bounds: tuple[int, int]) -> None:
        first, stop = bounds
        buffer = np.empty((n_bins, min(_CHUNK, stop - first)), dtype=np.complex128)
        for start in range(first, stop, _CHUNK):
            rows = slice(start, min(start + _CHUNK, stop))
            size = rows.stop - start
            gathered = buffer[:, :size]
            # Indices are in range by construction: "wrap" lets take write into ``out`` directly.
            np.take(layer.next_values, table[:, rows], out=gathered[:-1], mode="wrap")
            gathered[-1] = layer.next_values[rows]
            q = products(gathered)
            keys: NDArray[Any] = np.rint(q[:, part::2] * scale).astype(key_type, copy=False)
            keys *= n_actions
            keys += offsets
            best = (keys.min(axis=0) % n_actions).astype(np.int64)
            layer.chosen[rows] = best
            flat = best * (2 * size) + ramp[:size]
            layer.values.real[rows] = np.take(q, flat)
            ret = np.take(q, flat + 1)
            if layer.k > 0:
                ret -= targets.layer_overshoot(layer.k, rows)
            layer.values.imag[rows] = ret

    return solve_rows


def _value_bound(targets: TargetTables) -> float:
    """An upper bound on |W| of either objective: the largest final gap and every overshoot."""
    steps = int(targets.inner_sum[-1])
    gap = float(np.abs(targets.target).sum()) + steps
    return gap + steps * steps
