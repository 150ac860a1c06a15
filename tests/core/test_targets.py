import numpy as np
import pytest

from demoshape.core import targets


def test_uniform_target_of_the_paper_is_two_per_interval() -> None:
    counts = targets.largest_remainder(targets.uniform(6), 12)
    assert counts.tolist() == [2, 2, 2, 2, 2, 2]


def test_largest_remainder_gives_leftovers_to_largest_fractions_then_lower_index() -> None:
    assert targets.largest_remainder([0.5, 0.3, 0.2], 4).tolist() == [2, 1, 1]
    assert targets.largest_remainder([1, 1, 1], 4).tolist() == [2, 1, 1]
    assert targets.largest_remainder([1, 1, 1], 5).tolist() == [2, 2, 1]


@pytest.mark.parametrize("kind", targets.TARGET_KINDS)
@pytest.mark.parametrize("horizon", [1, 7, 20, 101])
def test_named_targets_round_to_the_horizon(kind: str, horizon: int) -> None:
    p = targets.named(kind, 10)
    assert p.sum() == pytest.approx(1.0)
    counts = targets.largest_remainder(p, horizon)
    assert counts.sum() == horizon
    assert np.all(np.abs(counts - p * horizon) < 1.0)


def test_normal_target_peaks_in_the_middle_and_is_symmetric() -> None:
    p = targets.normal(10)
    assert int(np.argmax(p)) in (4, 5)
    np.testing.assert_allclose(p, p[::-1])


def test_bimodal_target_has_two_modes() -> None:
    p = targets.bimodal(10)
    assert p[2] > p[4] and p[7] > p[5]
    weighted = targets.bimodal(10, weight=0.8)
    assert weighted[:5].sum() > 0.75


def test_custom_probabilities_are_normalised() -> None:
    np.testing.assert_allclose(targets.custom([1, 3]), [0.25, 0.75])


@pytest.mark.parametrize("bad", [[], [-1, 2], [0, 0], [float("nan"), 1]])
def test_bad_custom_probabilities_are_rejected(bad: list[float]) -> None:
    with pytest.raises(ValueError):
        targets.custom(bad)


@pytest.mark.parametrize("bad", [[1.5, 2], [-1, 3], [0, 0], []])
def test_bad_custom_counts_are_rejected(bad: list[float]) -> None:
    with pytest.raises(ValueError):
        targets.validated_counts(bad)


def test_custom_counts_must_match_the_number_of_intervals() -> None:
    with pytest.raises(ValueError, match="expected 3"):
        targets.validated_counts([1, 2], 3)


def test_unknown_target_kind_is_rejected() -> None:
    with pytest.raises(ValueError, match="unknown target"):
        targets.named("zipf", 4)
