import numpy as np
import pytest

from demoshape.core.binning import Binning, EdgeRule, OutOfRangeError, OutsideRule

PAPER = Binning(0.3, 1.5, 0.2)


def test_paper_binning_has_six_intervals_with_expected_edges() -> None:
    assert PAPER.n_bins == 6
    np.testing.assert_allclose(PAPER.edges, [0.3, 0.5, 0.7, 0.9, 1.1, 1.3, 1.5])
    np.testing.assert_allclose(PAPER.centres, [0.4, 0.6, 0.8, 1.0, 1.2, 1.4])


@pytest.mark.parametrize(
    ("value", "expected"),
    [(0.3, 0), (0.49, 0), (0.5, 1), (0.9, 3), (1.1, 4), (1.3, 5), (1.4999, 5), (1.5, 5)],
)
def test_intervals_are_left_closed_and_the_top_edge_is_in_the_last(
    value: float, expected: int
) -> None:
    assert PAPER.index(value) == expected


def test_outside_values_raise_by_default() -> None:
    with pytest.raises(OutOfRangeError, match="outside the valid range"):
        PAPER.index([0.4, 1.6])


def test_clip_rule_assigns_outside_values_to_edge_intervals() -> None:
    binning = Binning(0.3, 1.5, 0.2, outside=OutsideRule.CLIP)
    assert binning.index([0.0, 0.28, 3.0]).tolist() == [0, 0, 5]


def test_ignore_rule_skips_outside_values_when_counting() -> None:
    binning = Binning(0.3, 1.5, 0.2, outside="ignore")  # type: ignore[arg-type]
    assert binning.index([0.2, 0.4]).tolist() == [-1, 0]
    assert binning.counts([0.2, 0.4, 0.45, 1.5, 9.0]).tolist() == [2, 0, 0, 0, 0, 1]


def test_tolerance_widens_the_valid_range() -> None:
    binning = Binning(0.3, 1.5, 0.2, tolerance=0.025)
    assert binning.index(0.28) == 0
    assert binning.contains([0.28, 0.27]).tolist() == [True, False]


def test_counts_sum_to_number_of_values() -> None:
    values = np.linspace(0.3, 1.5, 37)
    assert PAPER.counts(values).sum() == 37


def test_normalised_feature_is_value_over_interval_length() -> None:
    np.testing.assert_allclose(PAPER.normalise([0.4, 1.0]), [2.0, 5.0])
    np.testing.assert_allclose(PAPER.position([0.3, 1.5]), [0.0, 6.0])


@pytest.mark.parametrize(
    ("low", "high", "width"),
    [(0.0, 1.0, 0.0), (1.0, 0.0, 0.1), (0.0, 1.0, 0.3), (0.0, float("nan"), 0.1)],
)
def test_invalid_binnings_are_rejected(low: float, high: float, width: float) -> None:
    with pytest.raises(ValueError):
        Binning(low, high, width)


def test_non_finite_values_are_rejected() -> None:
    with pytest.raises(ValueError, match="finite"):
        PAPER.index(float("nan"))


@pytest.mark.parametrize("edge", list(EdgeRule))
@pytest.mark.parametrize("tolerance", [0.0, 0.05])
def test_one_value_gets_the_interval_the_array_rule_gives(tolerance: float, edge: EdgeRule) -> None:
    binning = Binning(0.3, 1.5, 0.2, OutsideRule.IGNORE, tolerance, edge)
    edges = [float(e) for e in binning.edges]
    # Edges, a hair either side of them, the tolerance's bounds, and a fine grid.
    values = [e + d for e in edges for d in (-1e-12, 0.0, 1e-12, -1e-6, 1e-6)]
    values += [0.3 - tolerance, 1.5 + tolerance, 0.3 - tolerance - 1e-6, 1.5 + tolerance + 1e-6]
    values += [float(v) for v in np.linspace(0.0, 1.8, 1801)]
    values += [0.9, 0.7, 1.1, 1.3, float("nan"), float("inf"), -float("inf")]
    inside = binning.contains(values)
    finite = [v if np.isfinite(v) else 0.0 for v in values]
    indices = binning.index(finite)
    for value, valid, index in zip(values, inside, indices, strict=True):
        expected = int(index) if valid else None
        assert binning.interval_of(value) == expected, value


@pytest.mark.parametrize("width", [5e-324, 1e-320])
def test_a_width_whose_count_overflows_is_a_value_error(width: float) -> None:
    with pytest.raises(ValueError, match="too many intervals"):
        Binning(0.3, 1.5, width)


def test_the_edge_rule_decides_a_value_computed_on_an_edge() -> None:
    on_edge = 0.3 + 0.2 * 2  # 0.7 in float64, and (0.7 - 0.3) / 0.2 = 1.9999999999999998
    truncate = Binning(0.3, 1.5, 0.2, edge=EdgeRule.TRUNCATE)
    assert PAPER.edge is EdgeRule.ROBUST
    assert (PAPER.index(on_edge), PAPER.interval_of(on_edge)) == (2, 2)
    assert (truncate.index(on_edge), truncate.interval_of(on_edge)) == (1, 1)
    measured = [0.7, 1.0999999999999999, 0.8999999999999999]  # published backward throws
    assert PAPER.index(measured).tolist() == [2, 4, 3]
    assert truncate.index(measured).tolist() == [1, 3, 2]


def test_truncate_keeps_the_valid_range_the_tolerance_and_the_top_edge() -> None:
    values = [0.2, 0.28, 0.3, 0.5, 1.1, 1.5, 1.52, 1.6]
    robust = Binning(0.3, 1.5, 0.2, OutsideRule.IGNORE, 0.025)
    truncate = Binning(0.3, 1.5, 0.2, OutsideRule.IGNORE, 0.025, "truncate")  # type: ignore[arg-type]
    assert truncate.edge is EdgeRule.TRUNCATE
    assert (
        truncate.index(values).tolist()
        == robust.index(values).tolist()
        == [-1, 0, 0, 1, 4, 5, 5, -1]
    )
    assert truncate.contains(values).tolist() == robust.contains(values).tolist()
    with pytest.raises(ValueError):
        Binning(0.3, 1.5, 0.2, edge="round")  # type: ignore[arg-type]
