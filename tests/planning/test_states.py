import itertools

import numpy as np
import pytest

from demoshape.planning.states import CountIndex


def compositions(total: int, parts: int) -> list[tuple[int, ...]]:
    return [c for c in itertools.product(range(total + 1), repeat=parts) if sum(c) == total]


@pytest.mark.parametrize(("n_bins", "horizon"), [(1, 4), (2, 5), (3, 4), (5, 3)])
def test_ranks_are_a_bijection_onto_each_layer(n_bins: int, horizon: int) -> None:
    index = CountIndex(n_bins, horizon)
    for k in range(horizon + 1):
        vectors = np.array(compositions(k, n_bins), dtype=np.int64)
        ranks = index.rank(vectors)
        assert sorted(ranks.tolist()) == list(range(index.layer_size(k)))
        np.testing.assert_array_equal(index.unrank(k, ranks), vectors)


def test_successor_ranks_are_the_ranks_of_counts_plus_one() -> None:
    index = CountIndex(4, 6)
    vectors = np.array(compositions(5, 4), dtype=np.int64)
    successors = index.successor_ranks(vectors)
    for i in range(4):
        bumped = vectors.copy()
        bumped[:, i] += 1
        np.testing.assert_array_equal(successors[:, i], index.rank(bumped))


def test_layer_sizes_and_total_of_the_paper_sizes() -> None:
    assert CountIndex(6, 12).total_states() == 18564
    assert CountIndex(10, 20).total_states() == 30045015
