from pathlib import Path

import numpy as np
import pytest
from numpy.typing import NDArray

from demoshape.planning import ppo_training
from demoshape.planning.baselines import NaturalPlanner
from demoshape.planning.evaluation import evaluate_planner
from demoshape.planning.exact import ExactPlanner, solve
from demoshape.planning.ppo import PPOModel, PPOPlanner, features
from demoshape.planning.ppo_training import PAPER_SETTINGS, train_ppo
from demoshape.planning.problem import CollectionProblem

PROBLEM = CollectionProblem((2, 2, 2), 0.5)


class RandomPlanner:
    name = "random"
    checksum = "random"

    def __init__(self, n_bins: int) -> None:
        self.n_bins = n_bins
        self.rng = np.random.default_rng(0)

    def next_interval(self, counts: NDArray[np.int64]) -> int | None:
        return int(self.rng.integers(self.n_bins))


@pytest.fixture(scope="module")
def model() -> PPOModel:
    return train_ppo(PROBLEM, episodes=8000, seed=0, progress=False)


def test_training_runs_whole_rollouts_and_records_its_metadata(model: PPOModel) -> None:
    meta = model.metadata
    assert meta["problem"] == PROBLEM.describe()
    assert meta["seed"] == 0 and meta["episodes"] == 8000
    assert meta["episodes_trained"] == 8192  # 8 rollouts of 1024 episodes at once
    assert meta["settings"]["batch_size"] == 1024 and meta["settings"]["gamma"] == 1.0
    assert meta["settings"]["learning_rate"] == 1e-3
    assert meta["selected"]["of"] == 8 and 7 <= meta["selected"]["update"] <= 8
    assert set(meta["versions"]) == {"torch", "stable_baselines3", "gymnasium", "numpy"}
    assert meta["training_seconds"] > 0


def test_trained_policy_is_near_the_optimum_and_far_better_than_random(model: PPOModel) -> None:
    optimum = solve(PROBLEM, "deviation").expected_deviation
    trained, _ = evaluate_planner(PPOPlanner(model), PROBLEM, 2000, seed=1)
    random, _ = evaluate_planner(RandomPlanner(3), PROBLEM, 2000, seed=1)
    assert trained < 1.25 * optimum
    assert trained < 0.5 * random


def test_numpy_actor_matches_the_sb3_policy() -> None:
    import torch
    from stable_baselines3 import PPO

    env = ppo_training.CollectionVecEnv(PROBLEM, 128)
    agent = PPO("MlpPolicy", env, seed=3, device="cpu")
    head = agent.policy.action_net
    assert isinstance(head, torch.nn.Linear)
    torch.nn.init.normal_(head.weight)  # SB3 starts it near zero: make the logits differ
    model = PPOModel(PROBLEM, tuple(ppo_training.actor_layers(agent.policy)), {})
    counts = np.random.default_rng(0).multinomial(3, [1 / 3] * 3, size=20)
    obs = torch.as_tensor(features(counts, PROBLEM))
    with torch.no_grad():
        dist = agent.policy.get_distribution(obs)
        expected = torch.stack([dist.log_prob(torch.full((20,), a)) for a in range(3)], dim=1)
    logits = model.logits(counts)
    np.testing.assert_allclose(
        logits - np.log(np.exp(logits).sum(axis=1, keepdims=True)), expected.numpy(), atol=1e-5
    )
    actions, _ = agent.predict(obs.numpy(), deterministic=True)
    np.testing.assert_array_equal(logits.argmax(axis=1), actions)


def test_training_is_seeded() -> None:
    problem = CollectionProblem((2, 1, 1), 0.5)
    first = train_ppo(problem, episodes=2048, seed=5, progress=False)
    second = train_ppo(problem, episodes=2048, seed=5, progress=False)
    other = train_ppo(problem, episodes=2048, seed=6, progress=False)
    assert first.checksum() == second.checksum() != other.checksum()


def test_the_papers_settings_train_as_before() -> None:
    model = train_ppo(PROBLEM, episodes=1000, seed=0, progress=False, settings=PAPER_SETTINGS)
    meta = model.metadata
    assert meta["episodes_trained"] == 1024  # 8 rollouts of 128 episodes at once
    assert meta["settings"]["batch_size"] == 64 and meta["settings"]["learning_rate"] == 3e-4
    assert "selected" not in meta  # the final update's policy
    optimum = solve(PROBLEM, "deviation").expected_deviation
    trained, _ = evaluate_planner(PPOPlanner(model), PROBLEM, 2000, seed=1)
    assert trained < 1.25 * optimum


def test_save_and_load_round_trip(model: PPOModel, tmp_path: Path) -> None:
    path = tmp_path / "sub" / "model.npz"
    checksum = model.save(path)
    loaded = PPOModel.load(path)
    assert loaded.checksum() == checksum == model.checksum()
    assert loaded.problem == model.problem and loaded.metadata == model.metadata
    planner = PPOPlanner.from_file(path)
    assert planner.checksum == checksum and planner.name == "ppo"
    counts = np.random.default_rng(2).multinomial(4, [1 / 3] * 3, size=30)
    np.testing.assert_array_equal(loaded.logits(counts), model.logits(counts))


def test_damaged_files_are_rejected(model: PPOModel, tmp_path: Path) -> None:
    path = tmp_path / "model.npz"
    model.save(path)
    data = bytearray(path.read_bytes())
    data[len(data) // 2] ^= 0xFF
    damaged = tmp_path / "damaged.npz"
    damaged.write_bytes(bytes(data))
    with pytest.raises(ValueError):
        PPOModel.load(damaged)
    junk = tmp_path / "junk.npz"
    junk.write_bytes(b"not a model")
    with pytest.raises(ValueError, match="not a PPO model file"):
        PPOModel.load(junk)


def test_altered_weights_fail_the_checksum(model: PPOModel, tmp_path: Path) -> None:
    path = tmp_path / "model.npz"
    model.save(path)
    with np.load(path) as data:
        arrays = {name: data[name] for name in data.files}
    arrays["bias_00"] = arrays["bias_00"] + 1
    np.savez_compressed(path, **arrays)
    with pytest.raises(ValueError, match="checksum mismatch"):
        PPOModel.load(path)


def test_queries_return_an_interval_and_validate_the_state(model: PPOModel) -> None:
    planner = PPOPlanner(model)
    for counts in np.random.default_rng(4).multinomial(5, [1 / 3] * 3, size=20):
        assert planner.next_interval(counts) in (0, 1, 2)
    for bad in ([0, 0], [-1, 1, 0], [0.5, 0, 0], [2, 2, 2]):
        with pytest.raises(ValueError):
            planner.next_interval(np.array(bad))


def test_evaluation_agrees_with_the_exact_expected_deviation() -> None:
    policy = solve(PROBLEM, "deviation")
    mean, stderr = evaluate_planner(ExactPlanner(policy), PROBLEM, 4000, seed=0)
    assert 0 < stderr < 0.005
    assert abs(mean - policy.expected_deviation) < 4 * stderr


def test_evaluation_of_natural_collection_needs_the_teachers_distribution() -> None:
    with pytest.raises(ValueError, match="natural="):
        evaluate_planner(NaturalPlanner(), PROBLEM, 10, seed=0)
    for bad in ([0.5, 0.5], [0.6, 0.5, -0.1], [0.5, 0.4, 0.0]):
        with pytest.raises(ValueError, match="natural distribution"):
            evaluate_planner(NaturalPlanner(), PROBLEM, 10, seed=0, natural=bad)
    mean, _ = evaluate_planner(NaturalPlanner(), PROBLEM, 10, seed=0, natural=[1, 0, 0])
    assert mean == pytest.approx(4 / 6)  # all six land in the first interval
