"""Reward (paper eq. 5) and distribution deviation e_dev (paper eq. 6).

Convention: the reward after the k-th demonstration is the intermediate one for k < T and the
final one for k = T, where T is the horizon (the sum of the target counts).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray


def _pair(counts: ArrayLike, target: ArrayLike) -> tuple[NDArray[np.int64], NDArray[np.int64]]:
    c = np.asarray(counts, dtype=np.int64)
    t = np.asarray(target, dtype=np.int64)
    if c.shape[-1] != t.shape[-1]:
        raise ValueError(f"counts have {c.shape[-1]} intervals, the target has {t.shape[-1]}")
    return c, t


def intermediate_reward(counts: ArrayLike, target: ArrayLike) -> NDArray[np.float64]:
    """Eq. 5, t < T: sum_i min(0, n_targ^i - n^i), minus the overshoot of every interval."""
    c, t = _pair(counts, target)
    return np.asarray(np.minimum(0, t - c).sum(axis=-1), dtype=np.float64)


def final_reward(counts: ArrayLike, target: ArrayLike) -> NDArray[np.float64]:
    """Eq. 5, t = T: -sum_i |n_targ^i - n^i|."""
    c, t = _pair(counts, target)
    return np.asarray(-np.abs(t - c).sum(axis=-1), dtype=np.float64)


def reward(counts: ArrayLike, target: ArrayLike, step: int) -> NDArray[np.float64]:
    """Eq. 5 after the ``step``-th demonstration (1-based), by the convention of this module."""
    horizon = int(np.asarray(target).sum())
    if step >= horizon:
        return final_reward(counts, target)
    return intermediate_reward(counts, target)


def deviation(counts: ArrayLike, target: ArrayLike) -> NDArray[np.float64]:
    """Eq. 6: e_dev = sum_i |n_targ^i - n_T^i| / (2T), with T the sum of the target counts."""
    c, t = _pair(counts, target)
    horizon = t.sum(axis=-1)
    return np.asarray(np.abs(t - c).sum(axis=-1) / (2.0 * horizon), dtype=np.float64)
