"""Target distributions D_targ over the intervals (paper §III-B.4) and their integer counts.

Continuous targets are given in interval units (0 at the lower edge of the valid range, N at
the upper edge), integrated over each interval and renormalised over the N intervals.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.special import ndtr


def _validated(probabilities: NDArray[np.float64]) -> NDArray[np.float64]:
    if probabilities.ndim != 1 or probabilities.size == 0:
        raise ValueError("a target needs at least one interval")
    if not np.all(np.isfinite(probabilities)) or np.any(probabilities < 0):
        raise ValueError("target probabilities must be finite and not negative")
    total = float(probabilities.sum())
    if total <= 0:
        raise ValueError("target probabilities must not all be zero")
    return probabilities / total


def _gaussian_mass(n_bins: int, mean: float, sd: float) -> NDArray[np.float64]:
    if not (math.isfinite(mean) and math.isfinite(sd)) or sd <= 0:
        raise ValueError("a normal target needs a finite mean and a positive sd")
    edges = np.arange(n_bins + 1, dtype=np.float64)
    cdf: NDArray[np.float64] = ndtr((edges - mean) / sd)
    return np.diff(cdf)


def _check_bins(n_bins: int) -> None:
    if n_bins < 1:
        raise ValueError("the number of intervals must be at least 1")


def uniform(n_bins: int) -> NDArray[np.float64]:
    """Uniform target: every interval equally likely."""
    _check_bins(n_bins)
    return np.full(n_bins, 1.0 / n_bins)


def normal(n_bins: int, mean: float | None = None, sd: float | None = None) -> NDArray[np.float64]:
    """Normal target, truncated to the range; defaults: mean N/2, sd N/6 (interval units)."""
    _check_bins(n_bins)
    mean = n_bins / 2 if mean is None else mean
    sd = n_bins / 6 if sd is None else sd
    return _validated(_gaussian_mass(n_bins, mean, sd))


def bimodal(
    n_bins: int,
    means: tuple[float, float] | None = None,
    sd: float | None = None,
    weight: float = 0.5,
) -> NDArray[np.float64]:
    """Two-component normal mixture; defaults: means N/4 and 3N/4, sd N/10, weight 0.5.

    ``weight`` is the probability of the first component.
    """
    _check_bins(n_bins)
    if not 0.0 <= weight <= 1.0:
        raise ValueError("the bimodal weight must lie in [0, 1]")
    first, second = (n_bins / 4, 3 * n_bins / 4) if means is None else means
    sd = n_bins / 10 if sd is None else sd
    mass = weight * _gaussian_mass(n_bins, first, sd) + (1 - weight) * _gaussian_mass(
        n_bins, second, sd
    )
    return _validated(mass)


def custom(probabilities: ArrayLike) -> NDArray[np.float64]:
    """Custom target from non-negative weights (normalised to sum to 1)."""
    return _validated(np.asarray(probabilities, dtype=np.float64))


def largest_remainder(probabilities: ArrayLike, horizon: int) -> NDArray[np.int64]:
    """Integer target counts n_targ summing to ``horizon`` (Hamilton's largest-remainder rule).

    Each interval first gets ``floor(p_i * T)``; the demonstrations left over go one each to
    the intervals with the largest fractional parts, ties going to the lower interval index,
    so the result is deterministic.
    """
    if horizon < 1:
        raise ValueError("the horizon must be at least 1")
    p = _validated(np.asarray(probabilities, dtype=np.float64))
    quotas = p * horizon
    counts = np.floor(quotas + 1e-12).astype(np.int64)
    fractions = quotas - counts
    left = horizon - int(counts.sum())
    order = np.argsort(-fractions, kind="stable")
    counts[order[:left]] += 1
    return counts


def validated_counts(counts: ArrayLike, n_bins: int | None = None) -> NDArray[np.int64]:
    """Custom target counts, checked: whole, non-negative, not all zero, N of them if given."""
    arr = np.asarray(counts)
    if arr.ndim != 1 or arr.size == 0:
        raise ValueError("target counts must be a non-empty list")
    if not np.all(np.isfinite(arr.astype(np.float64))) or np.any(arr != np.round(arr)):
        raise ValueError("target counts must be whole numbers")
    result = arr.astype(np.int64)
    if np.any(result < 0):
        raise ValueError("target counts must not be negative")
    if result.sum() < 1:
        raise ValueError("target counts must not all be zero")
    if n_bins is not None and result.size != n_bins:
        raise ValueError(f"expected {n_bins} target counts, got {result.size}")
    return result


TARGET_KINDS = ("uniform", "normal", "bimodal")


def named(kind: str, n_bins: int) -> NDArray[np.float64]:
    """The target probabilities of a named kind with its default parameters."""
    if kind == "uniform":
        return uniform(n_bins)
    if kind == "normal":
        return normal(n_bins)
    if kind == "bimodal":
        return bimodal(n_bins)
    raise ValueError(f"unknown target {kind!r}; expected one of {', '.join(TARGET_KINDS)}")
