"""Backward induction over count vectors (paper §III-B.5), for the exact and adaptive planners.

Two objectives:

* ``deviation``: minimise the expected final e_dev (eq. 6);
* ``paper``: maximise the expected return of eq. 5 with gamma = 1, the intermediate reward after
  each demonstration k < T and the final one after the T-th.

Both expected values are computed for the chosen policy in the same pass, exactly, from the
value function. The actions are the rows of a response matrix P[a, k] = P(i_real = k | a): the N
interval centres of eq. 3-4 for the paper's planner, or a grid of aim points for continuous
aiming. Planning can start from counts already collected: the target is then what is still
missing (an interval already over its target has a negative entry). States are visited layer by
layer in blocks of bounded size, so memory stays bounded by two layers of values.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass
from enum import StrEnum
from typing import Any

import numpy as np
from numpy.typing import NDArray

from demoshape.planning.states import CountIndex, LayerBlocks

_CHUNK = 1 << 18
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


def backward_induction(
    remaining: NDArray[np.int64],
    responses: NDArray[np.float64],
    horizon: int,
    objective: Objective | str,
) -> Induction:
    """V_j(m) = opt_a sum_i P[a, i] W_{j+1}(m + e_i) over the r = sum(remaining) steps left.

    ``remaining`` is n_targ minus the counts so far, ``responses`` the A x N matrix P[a, i]
    and ``horizon`` the episode's T (the scale of eq. 6). For ``deviation``, W_r is e_dev and
    W_j = V_j. For ``paper``, W_j(m) = r_j(m) + V_j(m) with r_j of eq. 5 (intermediate before the
    last step, final after it) and W_r = r_r.
    """
    objective = Objective(objective)
    remaining = np.asarray(remaining, dtype=np.int64)
    steps = int(remaining.sum())
    if steps < 1:
        raise ValueError("no demonstrations are left to plan for")
    if responses.ndim != 2 or responses.shape[1] != remaining.size:
        raise ValueError(f"responses must have {remaining.size} columns, got {responses.shape}")
    p_transposed = np.ascontiguousarray(responses.T)
    layers = LayerBlocks(remaining)
    index = layers.index
    action_dtype = np.uint8 if responses.shape[0] <= 256 else np.uint16

    dev_next = np.empty(index.layer_size(steps))
    ret_next = np.empty_like(dev_next)
    for m in layers.blocks(steps):
        rows = slice(layers.block_start(m), layers.block_start(m) + layers.block_size(m))
        gap = layers.gap(steps, m)
        dev_next[rows] = gap / (2.0 * horizon)
        ret_next[rows] = -gap

    actions: list[NDArray[np.integer[Any]]] = [np.empty(0, dtype=action_dtype)] * steps
    for k in range(steps - 1, -1, -1):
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

    return Induction(tuple(actions), float(dev_next[0]), float(ret_next[0]), index)


def _chunks(layers: LayerBlocks, m: int) -> Iterator[tuple[int, NDArray[np.int64]]]:
    """Block m's successor ranks in pieces of at most ``_CHUNK`` rows, with their first rank."""
    ranks = layers.successor_ranks(m)
    first = layers.block_start(m)
    for offset in range(0, ranks.shape[0], _CHUNK):
        yield first + offset, ranks[offset : offset + _CHUNK]
