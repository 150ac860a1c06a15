"""The robot evaluation's pure parts: order, targets, played trajectories and the table."""

from __future__ import annotations

import numpy as np
import pytest

from demoshape.analysis.stats import paired
from demoshape.learning.bc import BCPolicy
from demoshape.learning.policy_rollout import rollout
from demoshape.learning.robot_trials import (
    PlannedTrial,
    TrialOutcome,
    analyse,
    checked_targets,
    hand_position,
    joint_limits,
    paper_targets,
    played_throw,
    trial_order,
)


def test_the_order_holds_every_pair_once_per_task_and_is_drawn_from_the_seed() -> None:
    order = trial_order(["backward", "forward"], ["active", "natural"], (0.5, 1.0, 1.5), 3)
    assert [t.task for t in order] == ["backward"] * 6 + ["forward"] * 6
    for task in ("backward", "forward"):
        pairs = sorted((t.target_m, t.condition) for t in order if t.task == task)
        assert pairs == sorted((x, c) for x in (0.5, 1.0, 1.5) for c in ("active", "natural"))
    assert order == trial_order(["backward", "forward"], ["active", "natural"], (0.5, 1.0, 1.5), 3)
    orders = {trial_order(["forward"], ["active", "natural"], (0.5, 1.0, 1.5), s) for s in range(8)}
    assert len(orders) > 1


def test_the_paper_test_sets_and_a_file_targets_are_checked() -> None:
    assert paper_targets("overall") == pytest.approx(tuple(np.linspace(0.3, 2.0, 18)))
    assert len(paper_targets("unseen")) == 19 and paper_targets("unseen")[0] == 1.55
    with pytest.raises(ValueError, match="overall and unseen"):
        paper_targets("seen")
    assert checked_targets([0.5, 1.0], "t.txt") == (0.5, 1.0)
    for values, message in (
        ([0.5], "give 2 to 200 targets, not 1"),
        ([0.5, float("nan")], "target 2"),
        ([0.5, 0.0], r"not a distance in \[0.05, 5.0\] m"),
        ([0.5, 0.5], "appears twice"),
    ):
        with pytest.raises(ValueError, match=message):
            checked_targets(values, "t.txt")


def test_a_played_throw_holds_the_hand_and_stays_within_the_joint_limits(
    balanced_policy: BCPolicy,
) -> None:
    played = played_throw(balanced_policy, 1.0, 0.4)
    lower, upper = joint_limits()
    assert played.joints.shape == (30, 6)
    assert np.all(played.joints[:, 5] == 0.4)
    assert np.all((lower <= played.joints) & (played.joints <= upper))
    raw = np.hstack([rollout(balanced_policy, 1.0, hand_position), np.full((30, 1), 7.0)])
    beyond = played_throw(balanced_policy, 1.0, 7.0)  # an RHand beyond its limit of 1
    assert beyond.beyond_limits_rad == pytest.approx(np.max(np.abs(raw - beyond.joints)))
    assert beyond.beyond_limits_rad >= 6.0
    assert np.all(beyond.joints[:, 5] == 1.0)
    np.testing.assert_array_equal(beyond.joints[:, :5], played.joints[:, :5])


def outcome(target: float, condition: str, landing: float | None) -> TrialOutcome:
    return TrialOutcome(PlannedTrial("forward", condition, target), landing)


def test_the_table_is_over_the_targets_every_condition_measured() -> None:
    rows = [
        outcome(0.5, "natural", 0.7),
        outcome(0.5, "active", 0.4),
        outcome(1.0, "natural", 0.6),
        outcome(1.0, "active", 1.1),
        outcome(1.5, "natural", 0.9),
        outcome(1.5, "active", 1.3),
        outcome(2.0, "natural", None),
        outcome(2.0, "active", 1.8),
    ]
    table = analyse("overall", rows)["forward"]
    natural = np.array([0.2, 0.4, 0.6])
    active = np.array([0.1, 0.1, 0.2])
    assert table["targets"] == [0.5, 1.0, 1.5]
    assert table["dropped_targets"] == [2.0] and table["skipped"] == 1
    assert table["summaries"]["natural"]["mean"] == pytest.approx(natural.mean())
    assert table["summaries"]["active"]["sd"] == pytest.approx(active.std())
    expected = paired(natural, active)
    assert table["comparison"]["t"] == pytest.approx(expected.t)
    assert table["comparison"]["cohens_d"] == pytest.approx(expected.cohens_d)


def test_too_few_complete_targets_give_no_test() -> None:
    one = analyse("overall", [outcome(0.5, "natural", 0.7), outcome(0.5, "active", 0.4)])
    assert one["forward"]["comparison"] is None
    assert one["forward"]["summaries"]["natural"]["n"] == 1
    none = analyse("overall", [outcome(0.5, "natural", None), outcome(0.5, "active", 0.4)])
    assert none["forward"]["summaries"] == {} and none["forward"]["targets"] == []
