"""Two binned features at once: a grid of N1 x N2 cells (beyond the paper, its §VI future work).

A cell is the pair of the two features' intervals (eq. 1 per axis), numbered row-major,
``cell = i1 * N2 + i2``, so every count vector, target, reward (eq. 5) and e_dev (eq. 6) of the
1-D method applies to a grid unchanged over its N1 * N2 cells. The teacher model is the product
of the two axes' eq. 3-4 responses, each with its own sigma_d, so the cell transition matrix is
the Kronecker product of the axes' matrices. The price of that product: the model says a
teacher's error along one feature is independent of the other's.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from demoshape.core import targets
from demoshape.core.binning import Binning
from demoshape.core.teacher import response_probabilities, sample_position, transition_matrix

Shape = tuple[int, int]


def check_shape(shape: Shape) -> Shape:
    """``shape`` as two ints of at least 1, or ``ValueError``."""
    if len(shape) != 2 or any(int(n) != n or n < 1 for n in shape):
        raise ValueError(f"a grid needs two axes of at least one interval each, got {shape}")
    return int(shape[0]), int(shape[1])


def grid_sigmas(sigma: float | tuple[float, ...]) -> tuple[float, float]:
    """sigma_d per axis: one value stands for both; each must be a positive number."""
    values = (sigma, sigma) if isinstance(sigma, int | float) else tuple(sigma)
    if len(values) != 2:
        raise ValueError(f"a grid takes one sigma or one per axis, got {len(values)}")
    for value in values:
        if not math.isfinite(value) or value <= 0:
            raise ValueError("sigma must be a positive number")
    return float(values[0]), float(values[1])


def cell_of(first: ArrayLike, second: ArrayLike, shape: Shape) -> NDArray[np.int64]:
    """The cell ``i1 * N2 + i2`` of each pair of intervals; ``-1`` where either is ``-1``."""
    n1, n2 = check_shape(shape)
    i1 = np.asarray(first, dtype=np.int64)
    i2 = np.asarray(second, dtype=np.int64)
    if np.any((i1 >= n1) | (i1 < -1)) or np.any((i2 >= n2) | (i2 < -1)):
        raise ValueError(f"an interval lies outside the {n1} x {n2} grid")
    return np.where((i1 < 0) | (i2 < 0), -1, i1 * n2 + i2)


def axes_of(cells: ArrayLike, shape: Shape) -> tuple[NDArray[np.int64], NDArray[np.int64]]:
    """The intervals (i1, i2) of each cell: the inverse of :func:`cell_of`."""
    n1, n2 = check_shape(shape)
    c = np.asarray(cells, dtype=np.int64)
    if np.any((c < 0) | (c >= n1 * n2)):
        raise ValueError(f"a cell lies outside 0..{n1 * n2 - 1}")
    return c // n2, c % n2


@dataclass(frozen=True)
class GridBinning:
    """Two features binned by eq. 1 each; a pair of values falls in one cell of the grid."""

    first: Binning
    second: Binning

    @property
    def shape(self) -> Shape:
        """(N1, N2)."""
        return self.first.n_bins, self.second.n_bins

    @property
    def n_cells(self) -> int:
        """N1 * N2."""
        return self.first.n_bins * self.second.n_bins

    def interval_of(self, first: float, second: float) -> int | None:
        """The cell of one pair, or ``None`` when either value is outside its valid range."""
        i1, i2 = self.first.interval_of(first), self.second.interval_of(second)
        return None if i1 is None or i2 is None else i1 * self.second.n_bins + i2

    def index(self, first: ArrayLike, second: ArrayLike) -> NDArray[np.int64]:
        """The cell of each pair by each axis' :class:`OutsideRule` (``-1``: ignored)."""
        return cell_of(self.first.index(first), self.second.index(second), self.shape)

    def counts(self, first: ArrayLike, second: ArrayLike) -> NDArray[np.int64]:
        """Counts per cell (eq. 1 over the cells, row-major) of the pairs."""
        cells = self.index(np.atleast_1d(first), np.atleast_1d(second)).ravel()
        return np.bincount(cells[cells >= 0], minlength=self.n_cells).astype(np.int64)


def probabilities(kinds: str | tuple[str, str], shape: Shape) -> NDArray[np.float64]:
    """A target over the cells: the product of a named 1-D kind per axis, row-major.

    One kind stands for both axes (``uniform`` is then uniform over the cells).
    """
    n1, n2 = check_shape(shape)
    first, second = (kinds, kinds) if isinstance(kinds, str) else kinds
    return np.outer(targets.named(first, n1), targets.named(second, n2)).ravel()


def target_counts(kinds: str | tuple[str, str], shape: Shape, horizon: int) -> NDArray[np.int64]:
    """n_targ over the cells: :func:`probabilities` by largest remainder, ties to the lower cell."""
    return targets.largest_remainder(probabilities(kinds, shape), horizon)


def grid_transition_matrix(shape: Shape, sigma: float | tuple[float, ...]) -> NDArray[np.float64]:
    """P[a, k] over the cells: kron(P1, P2) of the axes' eq. 3-4 matrices (aim: cell centres).

    Row ``a1 * N2 + a2``, column ``k1 * N2 + k2`` holds P1[a1, k1] * P2[a2, k2].
    """
    n1, n2 = check_shape(shape)
    s1, s2 = grid_sigmas(sigma)
    return np.asarray(np.kron(transition_matrix(n1, s1), transition_matrix(n2, s2)), np.float64)


def grid_response_probabilities(
    aim: tuple[float, float], shape: Shape, sigma: float | tuple[float, ...]
) -> NDArray[np.float64]:
    """P(cell = k | aim) for one aim point (interval units per axis): the axes' eq. 3-4 product."""
    n1, n2 = check_shape(shape)
    s1, s2 = grid_sigmas(sigma)
    first = response_probabilities(aim[0], s1, n1)
    second = response_probabilities(aim[1], s2, n2)
    return np.outer(first, second).ravel()


def sample_grid_position(
    aim: tuple[float, float],
    shape: Shape,
    sigma: float | tuple[float, ...],
    rng: np.random.Generator,
) -> tuple[float, float]:
    """A realised position (interval units per axis): each axis drawn as eq. 3-4 says, in order."""
    n1, n2 = check_shape(shape)
    s1, s2 = grid_sigmas(sigma)
    return sample_position(aim[0], s1, n1, rng), sample_position(aim[1], s2, n2, rng)
