"""Behavioural cloning on the paper's published forward demonstrations (§IV-B.5)."""

from collections.abc import Callable

import numpy as np
from numpy.typing import NDArray

from demoshape.analysis.paper_data import Condition, Demonstration, read_paper_data
from demoshape.learning.bc import BCConfig, train_bc
from demoshape.learning.dataset import transitions
from demoshape.learning.evaluation import evaluate
from demoshape.learning.policy_rollout import rollout
from demoshape.sim.kinematics import hand_positions
from demoshape.sim.throw_simulator import closed_form_landing_distance
from support.shared_data import FORWARD, needs_shared

pytestmark = needs_shared


def linear_fk(
    demonstrations: list[Demonstration],
) -> Callable[[NDArray[np.float64]], NDArray[np.float64]]:
    """A stand-in for the robot's FK: hand position as an affine fit of the arm joints."""
    joints = np.vstack([d.joints[:, :5] for d in demonstrations])
    hand = np.vstack([d.hand[:, :3] for d in demonstrations])
    design = np.hstack([joints, np.ones((joints.shape[0], 1))])
    coefficients, *_ = np.linalg.lstsq(design, hand, rcond=None)

    def fk(q: NDArray[np.float64]) -> NDArray[np.float64]:
        return np.append(q, 1.0) @ coefficients

    return fk


def test_training_on_the_natural_pool_shrinks_the_loss_and_rolls_out() -> None:
    pool = read_paper_data(FORWARD).condition(Condition.NATURAL)
    demonstrations = [d for p in pool for d in p.demonstrations]
    data = transitions(demonstrations)
    assert len(data) == 17 * 12 * 30
    policy = train_bc(
        data,
        condition="natural",
        participants=[p.participant for p in pool],
        config=BCConfig(epochs=4),
    )
    losses = policy.metadata.losses
    assert losses[-1] < losses[0]
    assert policy.metadata.participants == tuple(range(1, 18))
    trajectory = rollout(policy, 1.2, linear_fk(demonstrations))
    assert trajectory.shape == (30, 5)
    assert np.all(np.isfinite(trajectory))
    assert not np.allclose(trajectory[-1], trajectory[0])


def test_evaluation_with_the_simulated_pepper() -> None:
    """The policy rolled out through the simulator's FK and thrown in its ballistics."""
    pool = read_paper_data(FORWARD).condition(Condition.ACTIVE)[:4]
    data = transitions(d for p in pool for d in p.demonstrations)
    policy = train_bc(
        data, condition="active", participants=[1, 2, 3, 4], config=BCConfig(epochs=2)
    )

    def fk(q: NDArray[np.float64]) -> NDArray[np.float64]:
        return np.asarray(hand_positions(q)[0], dtype=np.float64)

    overall, unseen = evaluate({"active": policy}, fk, closed_form_landing_distance)
    assert overall.errors["active"].shape == (18,)
    assert unseen.errors["active"].shape == (19,)
    assert np.all(np.isfinite(overall.landings["active"]))
