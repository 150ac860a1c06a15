import dataclasses

import numpy as np
import pytest

from demoshape.planning.evaluation import evaluate_planner
from demoshape.planning.ppo import PPOPlanner
from demoshape.planning.ppo_selection import mean_deviation
from demoshape.planning.ppo_training import PPOSettings, train_ppo
from demoshape.planning.problem import CollectionProblem

PROBLEM = CollectionProblem((2, 1, 1), 0.5)
SETTINGS = PPOSettings(n_envs=16, batch_size=32, select_episodes=400)


def test_mean_deviation_is_the_monte_carlo_evaluation_of_the_same_draws() -> None:
    model = train_ppo(PROBLEM, episodes=32, seed=1, progress=False, settings=SETTINGS)
    uniforms = np.random.default_rng(9).random((300, PROBLEM.horizon))
    expected, _ = evaluate_planner(PPOPlanner(model), PROBLEM, 300, seed=9)
    assert mean_deviation(list(model.layers), PROBLEM, uniforms) == pytest.approx(expected)


def test_training_keeps_the_best_recent_policy_without_changing_the_training() -> None:
    keep_all = dataclasses.replace(SETTINGS, select_fraction=1.0)
    keep_none = dataclasses.replace(SETTINGS, select_fraction=0.0)
    best = train_ppo(PROBLEM, episodes=160, seed=4, progress=False, settings=keep_all)
    final = train_ppo(PROBLEM, episodes=160, seed=4, progress=False, settings=keep_none)
    assert "selected" not in final.metadata
    selected = best.metadata["selected"]
    assert selected["of"] == 10 and 1 <= selected["update"] <= 10
    uniforms = np.random.default_rng([4, 1]).random((400, PROBLEM.horizon))
    score = mean_deviation(list(best.layers), PROBLEM, uniforms)
    assert score == selected["mean_deviation"]
    assert score <= mean_deviation(list(final.layers), PROBLEM, uniforms)


def test_a_fraction_of_the_updates_are_candidates() -> None:
    quarter = dataclasses.replace(SETTINGS, select_fraction=0.25)
    model = train_ppo(PROBLEM, episodes=160, seed=4, progress=False, settings=quarter)
    selected = model.metadata["selected"]
    assert selected["of"] == 10 and 8 <= selected["update"] <= 10  # ceil(2.5) candidates
