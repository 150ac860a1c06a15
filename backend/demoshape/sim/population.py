"""A population of simulated teachers fitted to the paper's natural landings (§IV-B, §V-B).

Each of the paper's participants has a preferred distance (the mean of their natural-condition
landings) and a spread (the sample SD of those landings). The population is a normal over
preferred distances (mean and sample SD of the participants' means) and a log-normal over
spreads (mean and sample SD of the logs of their SDs): the log-normal keeps every spread
positive and fits the right-skewed SDs of the data better than a normal, at the price of a
long upper tail that no participant shows (the draw is capped at twice the largest SD seen).

The response to guidance is an assumption, since the data holds no instructed intervals: asked
for interval k, a teacher's realised position follows the paper's teacher model (eq. 3-4,
:func:`demoshape.core.teacher.sample_position`) around the aimed-at point with a bias
~ N(0, 0.5^2) and a spread ~ U(0.3, 1.0) of their own, in interval units; the continuous
position drawn (not an interval's centre) is the distance they mean the ball to land at.

This module takes plain arrays; reading the paper's files is the caller's (analysis) business.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from demoshape.core.binning import Binning
from demoshape.core.teacher import sample_position

BIAS_SD = 0.5
"""SD of a teacher's bias under guidance, in interval units (assumed)."""
SIGMA_RANGE = (0.3, 1.0)
"""Range of a teacher's spread under guidance, in interval units (assumed)."""


@dataclass(frozen=True)
class TeacherTraits:
    """One simulated teacher: natural habit (m) and response to guidance (interval units)."""

    preferred_m: float
    spread_m: float
    bias: float
    sigma: float

    def natural_distance(self, rng: np.random.Generator) -> float:
        """Where a throw without guidance is meant to land: N(preferred, spread)."""
        return float(max(rng.normal(self.preferred_m, self.spread_m), 0.0))

    def guided_distance(self, aim: float, binning: Binning, rng: np.random.Generator) -> float:
        """Where a throw is meant to land when aiming at position ``aim`` (interval units).

        Eq. 3-4 with this teacher's bias and spread: truncated to the valid range, so the
        realised interval is distributed as :func:`~demoshape.core.teacher.response_probabilities`
        says.
        """
        if not math.isfinite(aim):
            raise ValueError("the aim must be finite")
        position = sample_position(aim, self.sigma, binning.n_bins, rng, bias=self.bias)
        return float(binning.low + position * binning.width)


@dataclass(frozen=True)
class Population:
    """Preferred distance ~ N(mean, sd); natural spread ~ LogNormal(log_mean, log_sd), capped."""

    preferred_mean_m: float
    preferred_sd_m: float
    spread_log_mean: float
    spread_log_sd: float
    spread_max_m: float
    participants: int

    def as_dict(self) -> dict[str, Any]:
        """JSON-ready fields."""
        return asdict(self)

    def draw(
        self,
        count: int,
        rng: np.random.Generator,
        bias_sd: float = BIAS_SD,
        sigma_range: tuple[float, float] = SIGMA_RANGE,
    ) -> list[TeacherTraits]:
        """``count`` teachers drawn independently from the population."""
        if count < 1:
            raise ValueError("draw at least one teacher")
        if bias_sd < 0 or not 0 < sigma_range[0] <= sigma_range[1]:
            raise ValueError("the bias SD must not be negative and the spread range positive")
        preferred = rng.normal(self.preferred_mean_m, self.preferred_sd_m, count)
        spread = np.minimum(
            rng.lognormal(self.spread_log_mean, self.spread_log_sd, count), self.spread_max_m
        )
        bias = rng.normal(0.0, bias_sd, count)
        sigma = rng.uniform(sigma_range[0], sigma_range[1], count)
        return [
            TeacherTraits(float(p), float(s), float(b), float(g))
            for p, s, b, g in zip(preferred, spread, bias, sigma, strict=True)
        ]


def fit_population(landings: Sequence[ArrayLike]) -> Population:
    """The population of the module docstring from each participant's natural landings (m)."""
    if len(landings) < 2:
        raise ValueError("fitting a population needs at least 2 participants")
    means, sds = [], []
    for values in landings:
        v = np.asarray(values, dtype=np.float64)
        if v.ndim != 1 or v.size < 2 or not np.all(np.isfinite(v)):
            raise ValueError("each participant needs at least 2 finite landing distances")
        means.append(v.mean())
        sds.append(v.std(ddof=1))
    if min(sds) <= 0:
        raise ValueError("a participant whose landings are all equal has no spread to fit")
    logs = np.log(sds)
    return Population(
        preferred_mean_m=float(np.mean(means)),
        preferred_sd_m=float(np.std(means, ddof=1)),
        spread_log_mean=float(logs.mean()),
        spread_log_sd=float(logs.std(ddof=1)),
        spread_max_m=float(2 * max(sds)),
        participants=len(landings),
    )


PAPER_POPULATIONS = {
    "forward": Population(1.0026, 0.1316, -2.0209, 0.3951, 0.5674, 17),
    "backward": Population(0.9325, 0.1394, -1.9311, 0.3673, 0.5482, 17),
}
""":func:`fit_population` of the paper's natural landings per task (``../shared``), rounded,
so that the experiment runs where the data are absent (a test checks them against the data)."""
