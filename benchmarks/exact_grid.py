"""Exact solver on grids of two features: time and peak memory by (N1 x N2, T), query latency.

Each case runs in a fresh subprocess so that its peak resident memory is its own; the load
average of the machine is printed with the results, since the machine is shared.
Usage: PYTHONPATH=backend:benchmarks:tests .venv/bin/python benchmarks/exact_grid.py [--quick]
"""

from __future__ import annotations

import json
import os
import platform
import resource
import subprocess
import sys
import time
from datetime import UTC, datetime

import numpy as np

CASES = [(2, 2, 8), (2, 3, 12), (3, 3, 12), (3, 3, 18), (1, 9, 18)]
QUICK = [(2, 2, 8), (3, 3, 12)]


def run_case(n1: int, n2: int, horizon: int) -> dict[str, float]:
    """Solve the uniform target over an n1 x n2 grid at sigma 0.5 on both axes and measure it."""
    from demoshape.core.grid import target_counts
    from demoshape.planning.exact import ExactPlanner, solve
    from demoshape.planning.problem import CollectionProblem

    counts = target_counts("uniform", (n1, n2), horizon)
    problem = CollectionProblem(tuple(int(c) for c in counts), 0.5, grid=(n1, n2))
    policy = solve(problem, "deviation")
    planner = ExactPlanner(policy)
    rng = np.random.default_rng(0)
    cells = n1 * n2
    queries = [
        rng.multinomial(int(rng.integers(0, horizon)), [1 / cells] * cells) for _ in range(2000)
    ]
    started = time.perf_counter()
    for state in queries:
        planner.next_interval(state)
    per_query = (time.perf_counter() - started) / len(queries)
    return {
        "states": policy.states,
        "seconds": policy.seconds,
        "peak_mib": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024,
        "query_us": per_query * 1e6,
        "expected_deviation": policy.expected_deviation,
    }


def main() -> None:
    """Run every case in a subprocess and print a Markdown table."""
    if len(sys.argv) == 3 and sys.argv[1] == "--case":
        n1, n2, t = (int(x) for x in sys.argv[2].split(","))
        print(json.dumps(run_case(n1, n2, t)))
        return
    cases = QUICK if "--quick" in sys.argv else CASES
    print(
        f"machine: {platform.processor() or platform.machine()}, {os.cpu_count()} cores, "
        f"python {platform.python_version()}, {datetime.now(UTC):%Y-%m-%d %H:%M} UTC"
    )
    print(f"load average before: {os.getloadavg()[0]:.2f}")
    print("| grid | T | states | solve (s) | peak RSS (MiB) | query (µs) | optimal E[e_dev] |")
    print("|---|---|---|---|---|---|---|")
    for n1, n2, t in cases:
        out = subprocess.run(
            [sys.executable, __file__, "--case", f"{n1},{n2},{t}"],
            capture_output=True,
            text=True,
            check=True,
        ).stdout
        r = json.loads(out)
        print(
            f"| {n1} x {n2} | {t} | {r['states']:,} | {r['seconds']:.2f} | {r['peak_mib']:.0f} | "
            f"{r['query_us']:.1f} | {r['expected_deviation']:.6f} |"
        )
    print(f"load average after: {os.getloadavg()[0]:.2f}")


if __name__ == "__main__":
    main()
