from typing import Any

import numpy as np
import pytest
import torch
from stable_baselines3 import PPO

from demoshape.planning.ppo_training import CollectionVecEnv
from demoshape.planning.ppo_update import LeanPPO
from demoshape.planning.problem import CollectionProblem

PROBLEM = CollectionProblem((2, 1, 1), 0.5)
ENVS = 16


def agent(kind: type[PPO], **settings: Any) -> PPO:
    """A fresh agent: SB3 seeds numpy, torch and the env here, so agents are trained in turn."""
    return kind(
        "MlpPolicy",
        CollectionVecEnv(PROBLEM, ENVS),
        n_steps=PROBLEM.horizon,
        batch_size=24,  # the last minibatch of each epoch is shorter (64 samples)
        n_epochs=3,
        gamma=1.0,
        seed=11,
        device="cpu",
        **settings,
    )


def weights(model: PPO) -> list[np.ndarray]:
    return [p.detach().numpy().copy() for p in model.policy.parameters()]


@pytest.mark.filterwarnings("ignore:You have specified a mini-batch size")
@pytest.mark.parametrize("settings", [{}, {"ent_coef": 0.05, "learning_rate": 1e-3}])
def test_lean_updates_move_the_weights_exactly_as_sb3s(settings: dict[str, Any]) -> None:
    threads = torch.get_num_threads()
    torch.set_num_threads(1)
    try:
        start = weights(agent(LeanPPO, **settings))
        reference = agent(PPO, **settings).learn(total_timesteps=3 * ENVS * PROBLEM.horizon)
        lean = agent(LeanPPO, **settings).learn(total_timesteps=3 * ENVS * PROBLEM.horizon)
    finally:
        torch.set_num_threads(threads)
    assert lean.num_timesteps == reference.num_timesteps
    for before, expected, got in zip(start, weights(reference), weights(lean), strict=True):
        assert np.abs(expected - before).max() > 1e-4  # training moved every tensor
        np.testing.assert_allclose(got, expected, rtol=0, atol=1e-6)


@pytest.mark.filterwarnings("ignore:You have specified a mini-batch size")
@pytest.mark.parametrize("setting", [{"target_kl": 0.01}, {"clip_range_vf": 0.2}])
def test_lean_ppo_refuses_what_its_update_leaves_out(setting: dict[str, Any]) -> None:
    with pytest.raises(ValueError, match="neither clip_range_vf nor target_kl"):
        agent(LeanPPO, **setting)
