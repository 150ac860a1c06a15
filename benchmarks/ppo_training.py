"""PPO training budget against the exact optimum (paper §IV-A), and the PPO query latency.

N = 10, T = 20, sigma_d = 0.5, uniform target (2 per interval). Every (budget, seed) is one
``train_ppo`` call; its deterministic policy is evaluated by Monte Carlo (``evaluate_planner``,
the same episodes for every row) and divided by the exact optimum's expected e_dev (``solve``).
One "plain" row trains SB3's PPO with only the paper's settings (batch 64, lr 3e-4, gamma 1),
SB3's other defaults, a single ``ActiveCollectionEnv`` with the eq. 5 reward and counts / T as
observation, for the paper's 4000 episodes.

    PYTHONPATH=backend:benchmarks:tests .venv/bin/python benchmarks/ppo_training.py \
        [--budgets 1000 4000 ...] [--seeds 0 1 2] \
        [--eval-episodes 10000] [--no-plain] [--set batch_size=64 n_epochs=10 ...]

With ``--command`` it times the whole ``demoshape train-ppo --json`` command (default budget and
settings, a fresh process each: imports, training, saving) instead, on this checkout's code and,
with ``--old BACKEND``, on another checkout's ``backend`` directory (PYTHONPATH), the two in
turn for every seed (``--old-seeds``: only these for the old code). Each model file is
evaluated here the same way; the load average is printed before, during and after.

    PYTHONPATH=backend:benchmarks:tests .venv/bin/python benchmarks/ppo_training.py \
        --command --old ../main/backend --seeds 0 1 2
"""

from __future__ import annotations

import argparse
import dataclasses
import hashlib
import os
import platform
import resource
import statistics
import subprocess
import sys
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
BACKEND = Path(__file__).resolve().parents[1] / "backend"
DEMOSHAPE = Path(sys.executable).with_name("demoshape")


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


def parse_settings(assignments: list[str]) -> PPOSettings:
    """``PPOSettings`` with each ``FIELD=VALUE`` of ``--set`` (typed as the field's default)."""
    defaults = PPOSettings()
    changes: dict[str, Any] = {}
    for assignment in assignments:
        name, _, text = assignment.partition("=")
        default = getattr(defaults, name)
        if isinstance(default, tuple):
            changes[name] = tuple(int(part) for part in text.split(","))
        else:
            changes[name] = type(default)(text)
    return dataclasses.replace(defaults, **changes)


def train_budgets(args: argparse.Namespace, settings: PPOSettings, optimum: float) -> None:
    """Train every (budget, seed) in this process, evaluate it and print Markdown tables."""
    episodes = args.eval_episodes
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
        print_latency(last)


def print_latency(planner: PPOPlanner) -> None:
    """Save and reload the planner's model, then print its load time and query latency."""
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "model.npz"
        planner.model.save(path)
        started = time.perf_counter()
        loaded = PPOPlanner.from_file(path)
        load_ms = (time.perf_counter() - started) * 1e3
    mean_us, p99_us = latency(loaded)
    print(f"\nquery latency: mean {mean_us:.1f} µs, p99 {p99_us:.1f} µs; load {load_ms:.1f} ms")


def time_command(backend: Path, seed: int, out: Path) -> tuple[float, float]:
    """Wall and CPU seconds of ``demoshape train-ppo`` (default budget) run on ``backend``."""
    command = [str(DEMOSHAPE), "train-ppo", "--out", str(out), "--seed", str(seed), "--json"]
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    started = time.perf_counter()
    subprocess.run(
        command, env=os.environ | {"PYTHONPATH": str(backend)}, check=True, capture_output=True
    )
    wall = time.perf_counter() - started
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    return wall, after.ru_utime - before.ru_utime + after.ru_stime - before.ru_stime


def compare_commands(args: argparse.Namespace, optimum: float) -> None:
    """Time the whole command of the old code (``--old``) and this one, seed by seed, in turn."""
    codes = [("old", Path(args.old).resolve()), ("new", BACKEND)] if args.old else []
    codes = codes or [("new", BACKEND)]
    old_seeds = set(args.seeds if args.old_seeds is None else args.old_seeds)
    rows: list[tuple[str, int, float, float, float, int, float, float]] = []
    print(f"load before: {' '.join(f'{x:.2f}' for x in os.getloadavg())}", flush=True)
    with tempfile.TemporaryDirectory() as tmp:
        for seed in args.seeds:
            for code, backend in codes:
                if code == "old" and seed not in old_seeds:
                    continue
                out = Path(tmp) / f"{code}-{seed}.npz"
                wall, cpu = time_command(backend, seed, out)
                planner = PPOPlanner.from_file(out)
                meta = planner.model.metadata
                mean, se = evaluate_planner(planner, PROBLEM, args.eval_episodes, EVAL_SEED)
                row = (code, seed, wall, cpu, meta["training_seconds"], meta["episodes_trained"])
                rows.append((*row, mean, se))
                print(rows[-1], f"load {os.getloadavg()[0]:.2f}", flush=True)
    print(f"load after: {' '.join(f'{x:.2f}' for x in os.getloadavg())}")
    print(
        "\n| code | seed | episodes | command wall (s) | command CPU (s) | training (s) | "
        "E[e_dev] ± SE | ratio |"
    )
    print("|---|---|---|---|---|---|---|---|")
    for code, seed, wall, cpu, training, trained, mean, se in rows:
        print(
            f"| {code} | {seed} | {trained:,} | {wall:.1f} | {cpu:.1f} | {training:.1f} | "
            f"{mean:.5f} ± {se:.5f} | {mean / optimum:.3f} |"
        )
    print("\n| code | seeds | ratio seed 0 | ratio median | ratio max | wall max (s) |")
    print("|---|---|---|---|---|---|")
    for code, _ in codes:
        mine = [r for r in rows if r[0] == code]
        ratios = {r[1]: r[6] / optimum for r in mine}
        first = f"{ratios[0]:.3f}" if 0 in ratios else "-"
        print(
            f"| {code} | {len(mine)} | {first} | {statistics.median(ratios.values()):.3f} | "
            f"{max(ratios.values()):.3f} | {max(r[2] for r in mine):.1f} |"
        )


def main() -> None:
    """Train (or time whole commands), evaluate against the exact optimum, print tables."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--budgets", type=int, nargs="+", default=BUDGETS)
    parser.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2])
    parser.add_argument("--eval-episodes", type=int, default=10_000)
    parser.add_argument("--no-plain", action="store_true")
    parser.add_argument("--set", nargs="+", default=[], metavar="FIELD=VALUE")
    parser.add_argument("--command", action="store_true")
    parser.add_argument("--old", metavar="BACKEND")
    parser.add_argument("--old-seeds", type=int, nargs="+")
    args = parser.parse_args()
    settings = parse_settings(args.set)

    print(f"python {platform.python_version()}, {time.strftime('%Y-%m-%d %H:%M')}, {settings}")
    policy = solve(PROBLEM, "deviation")
    optimum = policy.expected_deviation
    exact_mc, exact_se = evaluate_planner(
        ExactPlanner(policy), PROBLEM, args.eval_episodes, EVAL_SEED
    )
    print(f"exact optimum E[e_dev] = {optimum:.6f}; Monte Carlo of the exact planner over")
    print(f"the same {args.eval_episodes} episodes: {exact_mc:.5f} ± {exact_se:.5f}", flush=True)
    if args.command:
        compare_commands(args, optimum)
    else:
        train_budgets(args, settings, optimum)


if __name__ == "__main__":
    main()
