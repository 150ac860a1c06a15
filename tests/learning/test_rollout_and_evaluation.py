import json

import numpy as np
import pytest
from numpy.typing import NDArray

from demoshape.learning.bc import BCPolicy
from demoshape.learning.evaluation import TEST_SETS, evaluate
from demoshape.learning.policy_rollout import rollout
from learning.throwing_world import START, demo, fk, land


def test_rollout_is_closed_loop_through_fk(balanced_policy: BCPolicy) -> None:
    seen: list[NDArray[np.float64]] = []

    def recording_fk(q: NDArray[np.float64]) -> tuple[float, float, float]:
        seen.append(q.copy())
        return fk(q)

    trajectory = rollout(balanced_policy, 0.9, recording_fk)
    assert trajectory.shape == (30, 5)
    np.testing.assert_allclose(trajectory[0], START)
    assert len(seen) == 29
    np.testing.assert_array_equal(np.array(seen), trajectory[:-1])
    np.testing.assert_array_equal(rollout(balanced_policy, 0.9, fk), trajectory)


def test_rollout_reproduces_a_demonstrated_throw(balanced_policy: BCPolicy) -> None:
    reference = demo(0.5)
    trajectory = rollout(balanced_policy, reference.landing_distance, fk)
    assert np.abs(trajectory - reference.joints[:, :5]).max() < 0.15
    assert land(trajectory) == pytest.approx(reference.landing_distance, abs=0.1)


def test_rollout_checks_its_inputs(balanced_policy: BCPolicy) -> None:
    with pytest.raises(ValueError, match="5 joint values"):
        rollout(balanced_policy, 0.9, fk, initial_joints=[0.0, 0.0])
    with pytest.raises(ValueError, match="finite"):
        rollout(balanced_policy, 0.9, lambda q: (np.nan, 0.0, 0.0))
    start = START + 0.05
    assert np.array_equal(rollout(balanced_policy, 0.9, fk, start, steps=3)[0], start)


def test_paper_test_sets() -> None:
    overall, unseen = TEST_SETS["overall"], TEST_SETS["unseen"]
    assert overall.size == 18 and (overall[0], overall[-1]) == (0.3, 2.0)
    assert unseen.size == 19 and (unseen[0], unseen[-1]) == (1.55, 2.0)
    np.testing.assert_allclose(np.diff(overall), 0.1)
    np.testing.assert_allclose(np.diff(unseen), 0.025)


def test_evaluation_measures_landing_error(
    balanced_policy: BCPolicy, imbalanced_policy: BCPolicy
) -> None:
    results = evaluate({"natural": imbalanced_policy, "active": balanced_policy}, fk, land)
    assert [r.name for r in results] == ["overall", "unseen"]
    overall = results[0]
    for condition, policy in (("natural", imbalanced_policy), ("active", balanced_policy)):
        expected = [abs(x - land(rollout(policy, x, fk))) for x in overall.targets]
        np.testing.assert_allclose(overall.errors[condition], expected)
    # the policy trained on short throws only cannot throw far; the balanced one can
    in_range = overall.targets <= 1.5
    assert overall.errors["active"][in_range].mean() < 0.15
    assert overall.errors["natural"][in_range].mean() > overall.errors["active"][in_range].mean()
    comparison = overall.comparison()
    assert comparison is not None and comparison.df == 17
    encoded = json.loads(json.dumps(results[1].as_dict()))
    assert encoded["comparison"]["df"] == 18
    assert len(encoded["errors"]["natural"]) == 19
    assert evaluate({"active": balanced_policy}, fk, land)[0].comparison() is None
