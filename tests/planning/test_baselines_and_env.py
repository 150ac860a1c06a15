import gymnasium
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

from demoshape.core.reward import deviation
from demoshape.planning import ENV_ID
from demoshape.planning.baselines import GreedyPlanner, NaturalPlanner
from demoshape.planning.env import ActiveCollectionEnv
from demoshape.planning.problem import CollectionProblem


def test_env_passes_the_gymnasium_checker() -> None:
    check_env(ActiveCollectionEnv((2, 2, 2, 2, 2, 2), 0.5), skip_render_check=True)


def test_registered_env_collects_the_horizon_and_reports_eq_5_rewards() -> None:
    env = gymnasium.make(ENV_ID, target_counts=(2, 1, 1), sigma=0.5)
    obs, _ = env.reset(seed=3)
    rewards, done, steps, info = [], False, 0, {}
    while not done:
        obs, r, done, truncated, info = env.step(env.action_space.sample())
        assert not truncated
        rewards.append(r)
        steps += 1
    assert steps == 4 and obs.sum() == 4
    assert rewards[-1] == -2 * 4 * info["deviation"]
    assert info["deviation"] == pytest.approx(float(deviation(obs.astype(int), [2, 1, 1])))


def test_deviation_reward_is_terminal_only() -> None:
    env = ActiveCollectionEnv((1, 1), 0.5, reward_kind="deviation")
    env.reset(seed=0)
    _, first, *_ = env.step(0)
    _, last, done, _, info = env.step(1)
    assert first == 0.0 and done and last == -info["deviation"]


def test_env_rejects_bad_actions_and_steps_after_the_end() -> None:
    env = ActiveCollectionEnv((1,), 0.5)
    env.reset(seed=0)
    with pytest.raises(ValueError):
        env.step(1)
    env.step(0)
    with pytest.raises(RuntimeError):
        env.step(0)


def test_natural_planner_gives_no_guidance() -> None:
    assert NaturalPlanner().next_interval(np.zeros(3, dtype=np.int64)) is None


def test_greedy_planner_matches_one_step_brute_force() -> None:
    problem = CollectionProblem((3, 1, 0, 2), 0.7)
    planner = GreedyPlanner(problem)
    rng = np.random.default_rng(1)
    for _ in range(50):
        counts = rng.multinomial(int(rng.integers(0, 6)), [0.25] * 4)
        expected = []
        for a in range(4):
            total = 0.0
            for j in range(4):
                nxt = counts.copy()
                nxt[j] += 1
                total += problem.transitions[a, j] * np.abs(problem.target - nxt).sum()
            expected.append(total)
        assert planner.next_interval(counts) == int(np.argmin(np.round(expected, 12)))
