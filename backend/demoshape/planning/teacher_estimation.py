"""Online Bayesian estimate of one teacher's bias and spread (beyond the paper's §VI limitation).

The teacher model generalises eq. 4: a demonstration asked for at aim point x (interval units)
lands at x + b + s * eps with eps ~ N(0, 1), where b is the teacher's bias (mean shift) and s
their spread. The posterior over (b, s) is kept exactly on a grid of hypotheses, which handles
what a conjugate normal / inverse-gamma model cannot: observations that are only seen when they
land inside the valid range (a truncated likelihood) and the renormalised response of eq. 3.

The prior comes from the protocol's sigma_d: b ~ N(0, sigma_d^2) and log s ~ N(log sigma_d,
0.5^2), so before any observation the predictive response is close to the paper's fixed model.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.special import log_ndtr

from demoshape.core.teacher import response_probabilities
from demoshape.planning.base import Observation

_BIAS_GRID = np.linspace(-2.0, 2.0, 81)
_SPREAD_GRID = np.geomspace(0.08, 2.5, 40)
_LOG_SPREAD_PRIOR_SD = 0.5
# Hypotheses below this share of the posterior are left out of the predictive response.
_NEGLIGIBLE = 1e-6


@dataclass(frozen=True)
class TeacherBelief:
    """Posterior summary: mean and SD of the bias and the spread (interval units)."""

    bias_mean: float
    bias_sd: float
    spread_mean: float
    spread_sd: float
    observations: int

    def as_dict(self) -> dict[str, Any]:
        """JSON-ready fields."""
        return asdict(self)


class TeacherPosterior:
    """Grid posterior over (bias, spread) for an N-interval valid range [0, N].

    ``truncated`` says whether only throws that landed inside the valid range are observed
    (the simulation of eq. 3), so that the likelihood is renormalised over it; in a study every
    throw is measured, valid or not, and the plain Gaussian likelihood applies.
    """

    def __init__(self, n_bins: int, sigma: float, *, truncated: bool) -> None:
        if n_bins < 1 or not sigma > 0:
            raise ValueError("need at least one interval and a positive sigma_d")
        self.n_bins = n_bins
        self.sigma = sigma
        self.truncated = truncated
        self._bias_values = _BIAS_GRID * max(1.0, 2 * sigma)
        self._spread_values = _SPREAD_GRID
        self._bias = self._bias_values[:, None]
        self._spread = self._spread_values[None, :]
        self._log_weight = (
            -0.5 * (self._bias / sigma) ** 2
            - 0.5 * (np.log(self._spread / sigma) / _LOG_SPREAD_PRIOR_SD) ** 2
        )
        self._observations = 0

    def update(self, observations: Sequence[Observation]) -> None:
        """Bayes' rule for each (aim, landing position) pair."""
        for obs in observations:
            if not (np.isfinite(obs.aim) and np.isfinite(obs.position)):
                raise ValueError("observations must be finite numbers")
            z = (obs.position - obs.aim - self._bias) / self._spread
            log_like = -0.5 * z**2 - np.log(self._spread)
            if self.truncated:
                centre = obs.aim + self._bias
                log_like = log_like - _log_mass(
                    -centre / self._spread, (self.n_bins - centre) / self._spread
                )
            self._log_weight = self._log_weight + log_like
            self._observations += 1

    def _weights(self) -> NDArray[np.float64]:
        w = np.exp(self._log_weight - self._log_weight.max())
        return np.asarray(w / w.sum(), dtype=np.float64)

    def belief(self) -> TeacherBelief:
        """Posterior means and SDs of bias and spread."""
        w = self._weights()
        bias_w, spread_w = w.sum(axis=1), w.sum(axis=0)
        bias_mean = float(bias_w @ self._bias_values)
        spread_mean = float(spread_w @ self._spread_values)
        bias_var = float(bias_w @ self._bias_values**2) - bias_mean**2
        spread_var = float(spread_w @ self._spread_values**2) - spread_mean**2
        return TeacherBelief(
            bias_mean=bias_mean,
            bias_sd=float(np.sqrt(max(bias_var, 0.0))),
            spread_mean=spread_mean,
            spread_sd=float(np.sqrt(max(spread_var, 0.0))),
            observations=self._observations,
        )

    def predictive(self, aims: ArrayLike) -> NDArray[np.float64]:
        """Posterior predictive P(i_real = k | aim) for each aim: shape (A, N), rows sum to 1.

        Each hypothesis contributes its renormalised response (eq. 3 with the mean shifted by
        its bias and its own spread), weighted by its posterior probability. The responses are
        computed once per distinct mean aim + bias (few, on a regular aim grid) and spread.
        """
        aims = np.atleast_1d(np.asarray(aims, dtype=np.float64))
        w = self._weights()
        bias_idx, spread_idx = np.nonzero(w > _NEGLIGIBLE * w.max())
        kept = w[bias_idx, spread_idx]
        centres = aims[:, None] + self._bias_values[None, :]
        unique, inverse = np.unique(np.round(centres, 9), return_inverse=True)
        inverse = inverse.reshape(centres.shape)
        used = np.unique(spread_idx)
        table = np.empty((self._spread_values.size, unique.size, self.n_bins))
        for s in used:
            table[s] = response_probabilities(unique, float(self._spread_values[s]), self.n_bins)
        gathered = table[spread_idx[None, :], inverse[:, bias_idx]]
        total = np.einsum("h,ahk->ak", kept / kept.sum(), gathered)
        return np.asarray(total / total.sum(axis=1, keepdims=True), dtype=np.float64)


def _log_mass(lower: NDArray[np.float64], upper: NDArray[np.float64]) -> NDArray[np.float64]:
    """log(Phi(upper) - Phi(lower)) without cancellation, on whichever tail is smaller."""
    flip = lower > 0
    lo = np.where(flip, -upper, lower)
    hi = np.where(flip, -lower, upper)
    log_hi, log_lo = log_ndtr(hi), log_ndtr(lo)
    return np.asarray(log_hi + np.log1p(-np.exp(log_lo - log_hi)), dtype=np.float64)
