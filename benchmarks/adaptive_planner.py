"""The adaptive planner against the paper's fixed model and the oracle (issue floors).

6 intervals, 12 demonstrations, uniform target, sigma_d = 0.5 for the fixed model. Two teacher
populations: biased (bias ~ N(0, 0.5^2), spread ~ U(0.3, 1.0)) and matched (bias 0, spread 0.5).
Also the adaptive decision latency at its worst (the first step, the broad prior).
Usage: PYTHONPATH=backend:benchmarks:tests .venv/bin/python benchmarks/adaptive_planner.py [TRIALS]
"""

from __future__ import annotations

import sys
import time

import numpy as np

from demoshape.analysis.simulated_collection import TeacherPopulation, run_planner
from demoshape.analysis.stats import paired
from demoshape.planning.adaptive import AdaptivePlanner
from demoshape.planning.base import Observation
from demoshape.planning.problem import CollectionProblem

PROBLEM = CollectionProblem((2,) * 6, 0.5)
POPULATIONS = {
    "biased (B = 0.5, spread U(0.3, 1.0))": TeacherPopulation(0.5, 0.3, 1.0),
    "matched (B = 0, spread 0.5)": TeacherPopulation(0.0, 0.5, 0.5),
}


def latency_ms(repeats: int = 50) -> tuple[float, float]:
    """Median and worst adaptive decision time: the first step, and one mid-episode."""
    planner = AdaptivePlanner(PROBLEM)
    first, middle = [], []
    history = [Observation(a + 0.5, a + 0.9) for a in range(6)]
    for _ in range(repeats):
        started = time.perf_counter()
        planner.decide(np.zeros(6, dtype=np.int64), [])
        first.append(time.perf_counter() - started)
        started = time.perf_counter()
        planner.decide(np.ones(6, dtype=np.int64), history)
        middle.append(time.perf_counter() - started)
    times = np.array(first + middle) * 1e3
    return float(np.median(times)), float(times.max())


def main() -> None:
    """Print the Markdown tables."""
    trials = int(sys.argv[1]) if len(sys.argv) > 1 else 400
    for label, population in POPULATIONS.items():
        results = {
            name: run_planner(name, PROBLEM, trials, 2026, None, population)[0]
            for name in ("exact", "adaptive", "oracle")
        }
        exact = np.array(results["exact"]["per_trial"])
        print(f"\n{label}, {trials} trials (seed 2026)\n")
        print("| planner | mean e_dev | SD | vs exact | paired t (df) | p |")
        print("|---|---|---|---|---|---|")
        for name, report in results.items():
            values = np.array(report["per_trial"])
            if name == "exact":
                test = "–"
                p = "–"
            else:
                comparison = paired(values, exact)
                test = f"{comparison.t:.2f} ({comparison.df:.0f})"
                p = f"{comparison.p:.1e}"
            ratio = values.mean() / exact.mean()
            mean, sd = values.mean(), values.std()
            print(f"| {name} | {mean:.4f} | {sd:.4f} | {ratio:.3f} | {test} | {p} |")
        gap = results["adaptive"]["deviation_mean"] / results["oracle"]["deviation_mean"] - 1
        print(f"\nadaptive vs oracle: {gap:+.1%}")
    median, worst = latency_ms()
    print(f"\nadaptive decision latency: median {median:.1f} ms, worst {worst:.1f} ms")


if __name__ == "__main__":
    main()
