import numpy as np
import pytest
from scipy.integrate import quad
from scipy.stats import norm

from demoshape.core.teacher import response_probabilities, sample_position, transition_matrix


def test_rows_sum_to_one_and_peak_on_the_diagonal() -> None:
    p = transition_matrix(6, 0.5)
    np.testing.assert_allclose(p.sum(axis=1), 1.0)
    assert np.all(np.argmax(p, axis=1) == np.arange(6))


def test_matches_eq_4_integrated_numerically_and_renormalised() -> None:
    n, sigma = 5, 0.8
    p = transition_matrix(n, sigma)
    for a in range(n):
        centre = a + 0.5
        mass = np.array([quad(norm.pdf, k, k + 1, args=(centre, sigma))[0] for k in range(n)])
        np.testing.assert_allclose(p[a], mass / mass.sum(), rtol=1e-9)


def test_inner_rows_are_symmetric_for_an_even_count() -> None:
    p = transition_matrix(6, 0.5)
    np.testing.assert_allclose(p, p[::-1, ::-1])


def test_small_sigma_approaches_the_identity() -> None:
    np.testing.assert_allclose(transition_matrix(4, 0.01), np.eye(4), atol=1e-12)


def test_aim_far_outside_goes_to_the_nearest_edge() -> None:
    p = response_probabilities([-1000.0, 1000.0], 0.1, 3)
    np.testing.assert_allclose(p, [[1, 0, 0], [0, 0, 1]])


def test_bias_shifts_the_response() -> None:
    shifted = response_probabilities(2.5, 0.5, 6, bias=1.0)
    np.testing.assert_allclose(shifted, transition_matrix(6, 0.5)[3])


@pytest.mark.parametrize("sigma", [0.0, -1.0, float("nan")])
def test_non_positive_sigma_is_rejected(sigma: float) -> None:
    with pytest.raises(ValueError):
        transition_matrix(3, sigma)


def test_sampled_positions_follow_the_model() -> None:
    rng = np.random.default_rng(0)
    draws = np.array([sample_position(1.5, 0.7, 4, rng) for _ in range(4000)])
    assert np.all((draws >= 0) & (draws <= 4))
    observed = np.bincount(np.minimum(draws.astype(int), 3), minlength=4) / draws.size
    np.testing.assert_allclose(observed, transition_matrix(4, 0.7)[1], atol=0.03)
