"""The grid of two binned features: cells, targets over cells, the 2-D teacher and its matrix."""

import numpy as np
import pytest

from demoshape.core import targets
from demoshape.core.binning import Binning, OutsideRule
from demoshape.core.grid import (
    GridBinning,
    axes_of,
    cell_of,
    grid_response_probabilities,
    grid_sigmas,
    grid_transition_matrix,
    probabilities,
    sample_grid_position,
    target_counts,
)
from demoshape.core.reward import deviation, final_reward, intermediate_reward, reward
from demoshape.core.teacher import transition_matrix


def brute_force(shape: tuple[int, int], sigmas: tuple[float, float]) -> np.ndarray:
    """P[a, k]: the joint density of the product Gaussian at cell a's centre integrated over each
    cell k by a 48 x 48-point Gauss-Legendre rule in two dimensions, renormalised over the grid."""
    n1, n2 = shape
    nodes, weights = np.polynomial.legendre.leggauss(48)
    unit, unit_weights = (nodes + 1) / 2, weights / 2  # on [0, 1]
    p = np.zeros((n1 * n2, n1 * n2))
    for a in range(n1 * n2):
        c1, c2 = a // n2 + 0.5, a % n2 + 0.5
        for k in range(n1 * n2):
            x, y = np.meshgrid(k // n2 + unit, k % n2 + unit, indexing="ij")
            density = np.exp(
                -((x - c1) ** 2) / (2 * sigmas[0] ** 2) - (y - c2) ** 2 / (2 * sigmas[1] ** 2)
            ) / (2 * np.pi * sigmas[0] * sigmas[1])
            p[a, k] = unit_weights @ density @ unit_weights
        p[a] /= p[a].sum()
    return p


@pytest.mark.parametrize(
    ("shape", "sigmas"), [((2, 2), (0.5, 0.5)), ((2, 3), (0.5, 0.8)), ((2, 3), (1.2, 0.3))]
)
def test_the_kronecker_matrix_is_the_product_gaussian_integrated_per_cell(
    shape: tuple[int, int], sigmas: tuple[float, float]
) -> None:
    p = grid_transition_matrix(shape, sigmas)
    np.testing.assert_allclose(p, brute_force(shape, sigmas), rtol=1e-7, atol=1e-12)
    np.testing.assert_allclose(p.sum(axis=1), 1.0)


def test_one_sigma_stands_for_both_axes_and_bad_ones_are_refused() -> None:
    np.testing.assert_array_equal(
        grid_transition_matrix((2, 3), 0.5), grid_transition_matrix((2, 3), (0.5, 0.5))
    )
    assert grid_sigmas(0.4) == (0.4, 0.4)
    for bad in ((0.5, 0.0), (0.5, float("nan")), (0.5, 0.5, 0.5), -1.0):
        with pytest.raises(ValueError, match="sigma"):
            grid_sigmas(bad)


def test_a_one_by_n_grid_is_the_one_dimensional_matrix() -> None:
    np.testing.assert_array_equal(grid_transition_matrix((1, 5), 0.5), transition_matrix(5, 0.5))
    np.testing.assert_array_equal(grid_transition_matrix((5, 1), 0.5), transition_matrix(5, 0.5))


def test_a_response_at_a_cell_centre_is_that_row_of_the_matrix() -> None:
    p = grid_transition_matrix((3, 4), (0.5, 0.7))
    np.testing.assert_allclose(grid_response_probabilities((1.5, 2.5), (3, 4), (0.5, 0.7)), p[6])


def test_cells_are_row_major_and_their_axes_come_back() -> None:
    cells = cell_of([0, 0, 1, 2, -1], [0, 2, 0, 2, 1], (3, 3))
    np.testing.assert_array_equal(cells, [0, 2, 3, 8, -1])
    i1, i2 = axes_of([0, 2, 3, 8], (3, 3))
    np.testing.assert_array_equal(i1, [0, 0, 1, 2])
    np.testing.assert_array_equal(i2, [0, 2, 0, 2])
    with pytest.raises(ValueError, match="outside"):
        cell_of([3], [0], (3, 3))
    with pytest.raises(ValueError, match="outside"):
        axes_of([9], (3, 3))
    with pytest.raises(ValueError, match="two axes"):
        cell_of([0], [0], (0, 3))


def test_a_pair_of_values_falls_in_one_cell_and_outside_either_range_in_none() -> None:
    grid = GridBinning(Binning(0.3, 1.5, 0.4), Binning(-0.3, 0.3, 0.2))
    assert grid.shape == (3, 3) and grid.n_cells == 9
    assert grid.interval_of(0.3, -0.3) == 0
    assert grid.interval_of(0.71, 0.05) == 4
    assert grid.interval_of(1.5, 0.3) == 8
    assert grid.interval_of(1.6, 0.0) is None
    assert grid.interval_of(1.0, -0.31) is None
    np.testing.assert_array_equal(
        grid.counts([0.3, 0.71, 0.8, 1.4], [-0.3, 0.05, 0.0, 0.2]), [1, 0, 0, 0, 2, 0, 0, 0, 1]
    )
    ignoring = GridBinning(
        Binning(0.3, 1.5, 0.4), Binning(-0.3, 0.3, 0.2, outside=OutsideRule.IGNORE)
    )
    assert ignoring.counts([0.5, 0.5], [0.0, 0.9]).sum() == 1


def test_a_target_over_cells_is_the_product_of_the_axes_kinds() -> None:
    np.testing.assert_allclose(probabilities("uniform", (3, 3)), np.full(9, 1 / 9))
    mixed = probabilities(("normal", "uniform"), (3, 2)).reshape(3, 2)
    np.testing.assert_allclose(mixed.sum(axis=1), targets.normal(3))
    np.testing.assert_allclose(mixed.sum(axis=0), [0.5, 0.5])
    with pytest.raises(ValueError, match="unknown target"):
        probabilities(("normal", "flat"), (3, 2))


def test_target_counts_go_by_largest_remainder_ties_to_the_lower_cell() -> None:
    # 20 over 9 equal cells: 2 each, the 2 left over to cells 0 and 1 (all remainders tie).
    np.testing.assert_array_equal(target_counts("uniform", (3, 3), 20), [3, 3, 2, 2, 2, 2, 2, 2, 2])
    # 18 over the normal product: the four corners tie for the two left over, cells 0 and 2 win.
    np.testing.assert_array_equal(
        target_counts("normal", (3, 3), 18).reshape(3, 3), [[1, 2, 1], [2, 8, 2], [0, 2, 0]]
    )


def test_reward_and_deviation_over_cells_are_the_one_dimensional_ones_on_flat_counts() -> None:
    target = np.array([[2, 2, 2], [2, 2, 2], [2, 2, 2]])
    counts = np.array([[4, 0, 2], [2, 3, 2], [0, 2, 3]])
    flat_target, flat = target.ravel(), counts.ravel()
    # e_dev = sum over cells |n_targ - n| / (2T): (2 + 2 + 0 + 0 + 1 + 0 + 2 + 0 + 1) / 36.
    assert float(deviation(flat, flat_target)) == pytest.approx(8 / 36)
    assert float(final_reward(flat, flat_target)) == -8
    assert float(intermediate_reward(flat, flat_target)) == -(2 + 1 + 1)
    assert float(reward(flat, flat_target, 18)) == -8
    assert float(reward(flat, flat_target, 10)) == -4


def test_a_sampled_position_falls_in_the_cells_as_the_matrix_says() -> None:
    rng = np.random.default_rng(3)
    shape, sigmas = (2, 3), (0.6, 0.9)
    draws = [sample_grid_position((0.5, 2.5), shape, sigmas, rng) for _ in range(1000)]
    cells = [min(int(x), 1) * 3 + min(int(y), 2) for x, y in draws]
    frequencies = np.bincount(cells, minlength=6) / len(cells)
    np.testing.assert_allclose(frequencies, grid_transition_matrix(shape, sigmas)[2], atol=0.05)
