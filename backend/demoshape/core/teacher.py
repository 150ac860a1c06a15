"""Teacher response model (paper eq. 3-4).

The normalised feature of the next demonstration is Gaussian around the aimed-at point with
the transition standard deviation sigma_d (interval units); its probability mass is integrated
over each interval and renormalised over the N intervals (eq. 3).
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.special import ndtr


def response_probabilities(
    aim: ArrayLike, sigma: float, n_bins: int, bias: float = 0.0
) -> NDArray[np.float64]:
    """P(i_real = k | aim) for each aim point (interval units, 0 at the lower edge).

    Eq. 4 with the mean at ``aim + bias``, renormalised over the intervals as in eq. 3.
    Returns an array of shape ``aim.shape + (n_bins,)`` whose last axis sums to 1.
    """
    if n_bins < 1:
        raise ValueError("the number of intervals must be at least 1")
    if not math.isfinite(sigma) or sigma <= 0:
        raise ValueError("sigma must be a positive number")
    centre = np.asarray(aim, dtype=np.float64)[..., None] + bias
    edges = np.arange(n_bins + 1, dtype=np.float64)
    z = (edges - centre) / sigma
    cdf, survival = ndtr(z), ndtr(-z)
    # Above the mean, differences of the survival function keep accuracy in the far tail,
    # so the matrix stays symmetric to the last digit.
    mass = np.where(
        z[..., :-1] > 0,
        survival[..., :-1] - survival[..., 1:],
        cdf[..., 1:] - cdf[..., :-1],
    )
    total = mass.sum(axis=-1, keepdims=True)
    far = total[..., 0] <= 1e-300
    if np.any(far):
        # Aimed so far outside that no interval has measurable mass: the nearest edge takes it.
        nearest = np.where(centre[..., 0] < n_bins / 2, 0, n_bins - 1)
        mass[far] = np.eye(n_bins)[nearest[far]]
        total = mass.sum(axis=-1, keepdims=True)
    return np.asarray(mass / total, dtype=np.float64)


def transition_matrix(n_bins: int, sigma: float) -> NDArray[np.float64]:
    """The N x N matrix P[a, k] = P(i_real = k | a) of eq. 3-4, aiming at interval centres."""
    centres = np.arange(n_bins, dtype=np.float64) + 0.5
    return response_probabilities(centres, sigma, n_bins)


def sample_position(
    aim: float, sigma: float, n_bins: int, rng: np.random.Generator, bias: float = 0.0
) -> float:
    """Draw a realised position (interval units) from the truncated Gaussian of eq. 3-4.

    The draw is Normal(aim + bias, sigma) conditioned on the valid range ``[0, N]``, so its
    interval is distributed exactly as :func:`response_probabilities` says.
    """
    from scipy.stats import truncnorm

    centre = aim + bias
    lo, hi = (0.0 - centre) / sigma, (n_bins - centre) / sigma
    value = float(truncnorm.rvs(lo, hi, loc=centre, scale=sigma, random_state=rng))
    return min(max(value, 0.0), float(n_bins))
