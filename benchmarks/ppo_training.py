"""PPO training budget against the exact optimum (paper §IV-A), and the PPO query latency.

N = 10, T = 20, sigma_d = 0.5, uniform target (2 per interval). Every (budget, seed) is one
``train_ppo`` call; its deterministic policy is evaluated by Monte Carlo (``evaluate_planner``,
the same episodes for every row) and divided by the exact optimum's expected e_dev (``solve``).
One "plain" row trains SB3's PPO with only the paper's settings (batch 64, lr 3e-4, gamma 1),
SB3's other defaults, a single ``ActiveCollectionEnv`` with the eq. 5 reward and counts / T as
observation, for the paper's 4000 episodes.

    .venv/bin/python benchmarks/ppo_training.py [--budgets 1000 4000 ...] [--seeds 0 1 2]
        [--eval-episodes 10000] [--no-plain] [--n-envs 128] [--episodes-per-rollout 1]
        [--reward deviation|paper]
"""

from __future__ import annotations

import argparse
import hashlib
import platform
import statistics
import tempfile
import time
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
from numpy.typing import NDArray

from demoshape.planning.base import Planner
from demoshape.planning.env import ActiveCollectionEnv
from demoshape.planning.evaluation import evaluate_planner
from demoshape.planning.exact import ExactPlanner, solve
from demoshape.planning.ppo import PPOPlanner
from demoshape.planning.ppo_training import DEFAULT_EPISODES, PPOSettings, train_ppo
from demoshape.planning.problem import CollectionProblem

PROBLEM = CollectionProblem((2,) * 10, 0.5)
BUDGETS = sorted({1000, 2000, 4000, 8000, 16000, DEFAULT_EPISODES, 32000})
EVAL_SEED = 2026


class PlainPPOPlanner:
    """SB3's own deterministic prediction for a model trained on counts / T."""

    name = "plain-ppo"

    def __init__(self, model: Any, problem: CollectionProblem) -> None:
        self.model = model
        self.horizon = problem.horizon
        self.checksum = hashlib.sha256(b"plain-ppo").hexdigest()

    def next_interval(self, counts: NDArray[np.int64]) -> int | None:
        """The argmax action at ``counts / T``."""
        action, _ = self.model.predict(counts / self.horizon, deterministic=True)
        return int(action)


def train_plain(problem: CollectionProblem, episodes: int, seed: int) -> tuple[Planner, float]:
    """SB3 PPO with the paper's settings only; returns the planner and the training seconds."""
    import torch
    from stable_baselines3 import PPO

    torch.set_num_threads(1)
    space = gym.spaces.Box(0.0, 1.0, shape=(problem.n_bins,), dtype=np.float32)
    env = gym.wrappers.TransformObservation(
        ActiveCollectionEnv(problem.target_counts, problem.sigma),
        lambda counts: (counts / problem.horizon).astype(np.float32),
        space,
    )
    started = time.perf_counter()
    model = PPO(
        "MlpPolicy", env, batch_size=64, learning_rate=3e-4, gamma=1.0, seed=seed, device="cpu"
    )
    model.learn(total_timesteps=episodes * problem.horizon)
    return PlainPPOPlanner(model, problem), time.perf_counter() - started


def latency(planner: Planner, queries: int = 10_000) -> tuple[float, float]:
    """Mean and 99th-percentile ``next_interval`` time (µs) on random non-final states."""
    rng = np.random.default_rng(0)
    n, horizon = PROBLEM.n_bins, PROBLEM.horizon
    states = [rng.multinomial(int(rng.integers(0, horizon)), [1 / n] * n) for _ in range(queries)]
    times = []
    for counts in states:
        started = time.perf_counter()
        planner.next_interval(counts)
        times.append(time.perf_counter() - started)
    return statistics.fmean(times) * 1e6, float(np.percentile(times, 99)) * 1e6


def main() -> None:
    """Train every (budget, seed), evaluate it and print Markdown tables."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--budgets", type=int, nargs="+", default=BUDGETS)
    parser.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2])
    parser.add_argument("--eval-episodes", type=int, default=10_000)
    parser.add_argument("--no-plain", action="store_true")
    parser.add_argument("--n-envs", type=int, default=PPOSettings().n_envs)
    parser.add_argument(
        "--episodes-per-rollout", type=int, default=PPOSettings().episodes_per_rollout
    )
    parser.add_argument("--reward", choices=["deviation", "paper"], default=PPOSettings().reward)
    args = parser.parse_args()
    episodes = args.eval_episodes
    settings = PPOSettings(
        n_envs=args.n_envs, episodes_per_rollout=args.episodes_per_rollout, reward=args.reward
    )

    print(f"python {platform.python_version()}, {time.strftime('%Y-%m-%d %H:%M')}, {settings}")
    policy = solve(PROBLEM, "deviation")
    optimum = policy.expected_deviation
    exact_mc, exact_se = evaluate_planner(ExactPlanner(policy), PROBLEM, episodes, EVAL_SEED)
    print(f"exact optimum E[e_dev] = {optimum:.6f}; Monte Carlo of the exact planner over")
    print(f"the same {episodes} episodes: {exact_mc:.5f} ± {exact_se:.5f}", flush=True)

    rows: list[tuple[str, int, int, float, float, float, float]] = []
    if not args.no_plain:
        planner, seconds = train_plain(PROBLEM, 4000, 0)
        mean, se = evaluate_planner(planner, PROBLEM, episodes, EVAL_SEED)
        rows.append(("plain SB3", 4000, 0, seconds, seconds, mean, se))
        print(rows[-1], flush=True)
    last: PPOPlanner | None = None
    for budget in args.budgets:
        for seed in args.seeds:
            cpu = time.process_time()
            model = train_ppo(
                PROBLEM, episodes=budget, seed=seed, progress=False, settings=settings
            )
            cpu = time.process_time() - cpu
            last = PPOPlanner(model)
            mean, se = evaluate_planner(last, PROBLEM, episodes, EVAL_SEED)
            seconds = model.metadata["training_seconds"]
            rows.append(("ppo", budget, seed, seconds, cpu, mean, se))
            print(rows[-1], flush=True)

    print(
        "\n| planner | episodes | seed | train wall (s) | train CPU (s) | E[e_dev] ± SE | ratio |"
    )
    print("|---|---|---|---|---|---|---|")
    for name, budget, seed, seconds, cpu, mean, se in rows:
        print(
            f"| {name} | {budget:,} | {seed} | {seconds:.1f} | {cpu:.1f} | "
            f"{mean:.5f} ± {se:.5f} | {mean / optimum:.3f} |"
        )
    print("\n| episodes | seeds | ratio mean | ratio max | train wall mean (s) |")
    print("|---|---|---|---|---|")
    for budget in args.budgets:
        mine = [r for r in rows if r[0] == "ppo" and r[1] == budget]
        ratios = [r[5] / optimum for r in mine]
        print(
            f"| {budget:,}{' (default)' if budget == DEFAULT_EPISODES else ''} | {len(mine)} | "
            f"{statistics.fmean(ratios):.3f} | {max(ratios):.3f} | "
            f"{statistics.fmean(r[3] for r in mine):.1f} |"
        )
    if last is not None:
        with tempfile.TemporaryDirectory() as tmp:
            path = Path(tmp) / "model.npz"
            last.model.save(path)
            started = time.perf_counter()
            loaded = PPOPlanner.from_file(path)
            load_ms = (time.perf_counter() - started) * 1e3
        mean_us, p99_us = latency(loaded)
        print(f"\nquery latency: mean {mean_us:.1f} µs, p99 {p99_us:.1f} µs; load {load_ms:.1f} ms")


if __name__ == "__main__":
    main()
