"""Descriptive and inferential statistics as the paper reports them (§V).

Means come with the population SD (ddof = 0), which is what the paper's tables give. Cohen's d
is the mean difference over the root-mean-square of the two sample SDs (ddof = 1), which is the
formula that reproduces the paper's effect sizes. For paired samples, d_z and d_av follow
Lakens (2013), "Calculating and reporting effect sizes to facilitate cumulative science",
Frontiers in Psychology 4:863, eq. 6 and 10, with sample SDs (ddof = 1). The t-tests import
``scipy.stats`` when first called, so that the server starts without it; the price is that a
process's first test pays the import (a few tenths of a second).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike


@dataclass(frozen=True)
class Summary:
    """Mean and population SD of a sample."""

    mean: float
    sd: float
    n: int

    def as_dict(self) -> dict[str, Any]:
        """JSON-ready fields."""
        return asdict(self)


@dataclass(frozen=True)
class Comparison:
    """A t-test between two conditions with its effect size."""

    t: float
    df: float
    p: float
    cohens_d: float

    def as_dict(self) -> dict[str, Any]:
        """JSON-ready fields; NaN (a degenerate test) becomes null."""
        return {
            k: (None if isinstance(v, float) and math.isnan(v) else v)
            for k, v in asdict(self).items()
        }


def summarise(values: ArrayLike) -> Summary:
    """Mean and population SD (ddof = 0)."""
    v = np.asarray(values, dtype=np.float64)
    if v.size == 0:
        raise ValueError("cannot summarise an empty sample")
    return Summary(float(v.mean()), float(v.std(ddof=0)), int(v.size))


def cohens_d(first: ArrayLike, second: ArrayLike) -> float:
    """(mean_1 - mean_2) / sqrt((s_1^2 + s_2^2) / 2), with sample SDs (ddof = 1)."""
    a = np.asarray(first, dtype=np.float64)
    b = np.asarray(second, dtype=np.float64)
    pooled = math.sqrt((a.var(ddof=1) + b.var(ddof=1)) / 2)
    if pooled == 0:
        return math.nan
    return float((a.mean() - b.mean()) / pooled)


def cohens_dz(first: ArrayLike, second: ArrayLike) -> float:
    """d_z = mean(first - second) / SD(first - second), SD with ddof = 1 (Lakens eq. 6)."""
    diff = np.asarray(first, dtype=np.float64) - np.asarray(second, dtype=np.float64)
    if diff.size < 2:
        raise ValueError("d_z needs at least 2 pairs")
    sd = diff.std(ddof=1)
    return math.nan if sd == 0 else float(diff.mean() / sd)


def cohens_dav(first: ArrayLike, second: ArrayLike) -> float:
    """d_av = (mean_1 - mean_2) / ((s_1 + s_2) / 2), sample SDs (ddof = 1) (Lakens eq. 10)."""
    a = np.asarray(first, dtype=np.float64)
    b = np.asarray(second, dtype=np.float64)
    if a.size < 2 or b.size < 2:
        raise ValueError("d_av needs at least 2 values in each sample")
    average = (a.std(ddof=1) + b.std(ddof=1)) / 2
    return math.nan if average == 0 else float((a.mean() - b.mean()) / average)


def paired(first: ArrayLike, second: ArrayLike) -> Comparison:
    """Paired-samples t-test of first vs second (df = n - 1) with Cohen's d."""
    a = np.asarray(first, dtype=np.float64)
    b = np.asarray(second, dtype=np.float64)
    if a.shape != b.shape or a.size < 2:
        raise ValueError("a paired test needs two samples of the same size, at least 2")
    from scipy import stats

    result = stats.ttest_rel(a, b)
    return Comparison(
        float(result.statistic), float(a.size - 1), float(result.pvalue), cohens_d(a, b)
    )


def independent(first: ArrayLike, second: ArrayLike) -> Comparison:
    """Independent-samples t-test (Student's, equal variances) with Cohen's d."""
    a = np.asarray(first, dtype=np.float64)
    b = np.asarray(second, dtype=np.float64)
    if a.size < 2 or b.size < 2:
        raise ValueError("an independent test needs at least 2 values in each group")
    from scipy import stats

    result = stats.ttest_ind(a, b)
    return Comparison(
        float(result.statistic), float(a.size + b.size - 2), float(result.pvalue), cohens_d(a, b)
    )
