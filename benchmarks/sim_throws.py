"""Simulated throws per second: pybullet flights, closed-form landings and teacher demos.

Usage: PYTHONPATH=backend:benchmarks:tests .venv/bin/python benchmarks/sim_throws.py [--quick]
Prints one JSON object. Single process (one pybullet DIRECT client), 1 ms physics step.
"""

from __future__ import annotations

import json
import os
import platform
import sys
import time
from collections.abc import Callable

import numpy as np

from demoshape.sim.parametric import swing_trajectory
from demoshape.sim.teacher import SimulatedTeacher
from demoshape.sim.throw_simulator import BallisticSimulator, closed_form_landing_distance


def rate(run: Callable[[int], object], n: int) -> float:
    """Calls per second of ``run(i)`` over ``n`` calls, after one warm-up call."""
    run(0)
    started = time.perf_counter()
    for i in range(n):
        run(i)
    return n / (time.perf_counter() - started)


def main() -> None:
    """Measure and print the rates."""
    n = 100 if "--quick" in sys.argv else 1000
    efforts = np.random.default_rng(0).uniform(0.2, 1.0, size=n + 1)
    trajectories = [swing_trajectory(float(e)) for e in efforts]
    with BallisticSimulator() as sim, SimulatedTeacher(0) as teacher:
        flights = [sim.throw(q).flight for q in trajectories[:50]]
        result = {
            "machine": f"{platform.machine()}, {os.cpu_count()} cores",
            "python": platform.python_version(),
            "throws": n,
            "pybullet_throws_per_s": rate(lambda i: sim.throw(trajectories[i]), n),
            "closed_form_throws_per_s": rate(
                lambda i: closed_form_landing_distance(trajectories[i]), n
            ),
            "teacher_demos_per_s": rate(
                lambda i: teacher.demonstrate(None if i % 2 else 0.9), n // 4
            ),
            "mean_flight_steps": float(np.mean([len(f.times_s) - 1 for f in flights])),
        }
    print(json.dumps(result, indent=2))


if __name__ == "__main__":
    main()
