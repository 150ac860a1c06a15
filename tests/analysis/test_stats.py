import math

import numpy as np
import pytest
from scipy import stats as scipy_stats

from demoshape.analysis.stats import (
    cohens_d,
    cohens_dav,
    cohens_dz,
    independent,
    paired,
    summarise,
)


def test_summary_uses_the_population_sd() -> None:
    s = summarise([1.0, 2.0, 3.0, 4.0])
    assert s.mean == 2.5
    assert s.sd == pytest.approx(math.sqrt(1.25))
    assert s.n == 4


def test_cohens_d_is_mean_difference_over_rms_of_sample_sds() -> None:
    a, b = [1.0, 2.0, 3.0], [2.0, 4.0, 6.0]
    expected = (2.0 - 4.0) / math.sqrt((1.0 + 4.0) / 2)
    assert cohens_d(a, b) == pytest.approx(expected)


def test_paired_test_matches_scipy_and_has_n_minus_1_df() -> None:
    rng = np.random.default_rng(0)
    a = rng.normal(0.5, 0.1, 17)
    b = a - rng.normal(0.3, 0.1, 17)
    result = paired(a, b)
    reference = scipy_stats.ttest_rel(a, b)
    assert result.t == pytest.approx(reference.statistic)
    assert result.p == pytest.approx(reference.pvalue)
    assert result.df == 16


def test_independent_test_has_pooled_df() -> None:
    result = independent([1, 2, 3, 4], [3, 4, 5, 6, 7])
    assert result.df == 7
    assert result.t < 0


def test_degenerate_effect_size_is_reported_as_null() -> None:
    result = paired([1.0, 1.0, 1.0], [1.0, 1.0, 1.0])
    assert result.as_dict()["cohens_d"] is None


@pytest.mark.parametrize(("a", "b"), [([1.0], [2.0]), ([1.0, 2.0], [1.0, 2.0, 3.0])])
def test_paired_test_needs_matching_samples(a: list[float], b: list[float]) -> None:
    with pytest.raises(ValueError):
        paired(a, b)


def test_d_z_is_the_mean_difference_over_the_sd_of_the_differences() -> None:
    # Differences 1, 0, 2, 3: mean 1.5, sample SD sqrt(5/3).
    a, b = [1.0, 2.0, 3.0, 4.0], [0.0, 2.0, 1.0, 1.0]
    assert cohens_dz(a, b) == pytest.approx(1.5 / math.sqrt(5 / 3))
    assert cohens_dz(a, b) == pytest.approx(1.161895, abs=1e-6)


def test_d_av_is_the_mean_difference_over_the_average_sample_sd() -> None:
    # Means 2.5 and 1.0; sample SDs sqrt(5/3) and sqrt(2/3).
    a, b = [1.0, 2.0, 3.0, 4.0], [0.0, 2.0, 1.0, 1.0]
    assert cohens_dav(a, b) == pytest.approx(1.5 / ((math.sqrt(5 / 3) + math.sqrt(2 / 3)) / 2))
    assert cohens_dav(a, b) == pytest.approx(1.423494, abs=1e-6)


def test_d_z_and_d_av_are_undefined_without_spread() -> None:
    assert math.isnan(cohens_dz([1.0, 2.0], [0.0, 1.0]))
    assert math.isnan(cohens_dav([1.0, 1.0], [2.0, 2.0]))
    with pytest.raises(ValueError):
        cohens_dz([1.0], [2.0])
