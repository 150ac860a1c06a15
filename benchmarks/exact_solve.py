"""Exact-solver time and peak memory by (N, T), and planner query latency.

Each (N, T) case runs in a fresh subprocess so that its peak resident memory is its own.
Usage: PYTHONPATH=backend:benchmarks:tests .venv/bin/python benchmarks/exact_solve.py [--quick]
"""

from __future__ import annotations

import json
import platform
import resource
import subprocess
import sys
import time

import numpy as np

CASES = [(6, 12), (8, 16), (10, 15), (10, 20), (6, 30)]
QUICK = [(6, 12), (8, 16)]


def run_case(n_bins: int, horizon: int) -> dict[str, float]:
    """Solve uniform N x T at sigma 0.5 in this process and measure it."""
    from demoshape.core.targets import largest_remainder, uniform
    from demoshape.planning.exact import ExactPlanner, solve
    from demoshape.planning.problem import CollectionProblem

    problem = CollectionProblem(
        tuple(int(c) for c in largest_remainder(uniform(n_bins), horizon)), 0.5
    )
    policy = solve(problem, "deviation")
    planner = ExactPlanner(policy)
    rng = np.random.default_rng(0)
    queries = [
        rng.multinomial(int(rng.integers(0, horizon)), [1 / n_bins] * n_bins) for _ in range(2000)
    ]
    started = time.perf_counter()
    for counts in queries:
        planner.next_interval(counts)
    per_query = (time.perf_counter() - started) / len(queries)
    return {
        "bins": n_bins,
        "horizon": horizon,
        "states": policy.states,
        "seconds": policy.seconds,
        "peak_mib": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024,
        "query_us": per_query * 1e6,
        "expected_deviation": policy.expected_deviation,
    }


def main() -> None:
    """Run every case in a subprocess and print a Markdown table."""
    if len(sys.argv) == 3 and sys.argv[1] == "--case":
        n, t = (int(x) for x in sys.argv[2].split(","))
        print(json.dumps(run_case(n, t)))
        return
    cases = QUICK if "--quick" in sys.argv else CASES
    print(
        f"machine: {platform.processor() or platform.machine()}, python {platform.python_version()}"
    )
    print("| N | T | states | solve (s) | peak RSS (MiB) | query (µs) | optimal E[e_dev] |")
    print("|---|---|---|---|---|---|---|")
    for n, t in cases:
        out = subprocess.run(
            [sys.executable, __file__, "--case", f"{n},{t}"],
            capture_output=True,
            text=True,
            check=True,
        ).stdout
        r = json.loads(out)
        print(
            f"| {n} | {t} | {r['states']:,} | {r['seconds']:.2f} | {r['peak_mib']:.0f} | "
            f"{r['query_us']:.1f} | {r['expected_deviation']:.6f} |"
        )


if __name__ == "__main__":
    main()
