"""Whole-command times of the exact solver beside a C reference and the previous solver.

In one run, interleaved ``--rounds`` times so that a changing load hits all alike:

* ``reference``: ``exact_reference.c`` (single-thread backward induction in C over
  combinadic-ranked count vectors, the same tie rule), compiled here with ``cc -O2``;
* ``new``: ``demoshape solve --bins N --horizon T --json`` from this checkout;
* ``old``: the same command from a detached git worktree of ``--old`` (default: the layered
  per-state solver, before the shortfall classes), made in a temporary directory and removed
  afterwards.

With ``--simulate`` it also times ``demoshape simulate --json`` (the paper's table and sweep,
15 exact solves) for new and old, each with a fresh, empty cache. Each time is the wall time of
the whole command (interpreter start, imports, solve, output); peak memory is the command's
own (``wait4``; the solver runs in one process). The reference's actions are compared byte
for byte with the policy file the new command writes in the timed commands' environment. Run it
under ``nice``; it prints the load before and after.

    PYTHONPATH=backend:benchmarks:tests nice .venv/bin/python benchmarks/exact_speed.py \
        [--rounds 3] [--simulate]
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import subprocess
import sys
import tempfile
import time
from collections.abc import Sequence
from datetime import UTC, datetime
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
PREVIOUS = "7ee1c08"


def timed(command: Sequence[str], env: dict[str, str]) -> tuple[float, float, str]:
    """Wall seconds, peak RSS (MiB) and stdout of one command."""
    started = time.perf_counter()
    with tempfile.TemporaryFile() as out:
        process = subprocess.Popen(command, stdout=out, stderr=subprocess.DEVNULL, env=env)
        _, status, usage = os.wait4(process.pid, 0)
        seconds = time.perf_counter() - started
        process.returncode = os.waitstatus_to_exitcode(status)
        out.seek(0)
        text = out.read().decode()
    if process.returncode != 0:
        raise RuntimeError(f"{command[0]} exited {process.returncode}")
    return seconds, usage.ru_maxrss / 1024, text


def reference_input(path: Path, n_bins: int, horizon: int) -> None:
    """The C reference's input: sizes, objective, the uniform target and P of eq. 3-4."""
    from demoshape.core.targets import largest_remainder, uniform
    from demoshape.planning.problem import CollectionProblem

    counts = tuple(int(c) for c in largest_remainder(uniform(n_bins), horizon))
    problem = CollectionProblem(counts, 0.5)
    rows = [" ".join(f"{x:.17g}" for x in row) for row in problem.transitions]
    path.write_text(f"{n_bins} {horizon} 0\n{' '.join(map(str, counts))}\n" + "\n".join(rows))


def same_actions(actions_file: Path, policy_file: Path) -> bool:
    """Whether the reference chose what the new solver's policy file holds, state for state."""
    from demoshape.planning.exact import SolvedPolicy

    ours = np.concatenate(SolvedPolicy.load(policy_file).actions)
    theirs = np.fromfile(actions_file, dtype=np.uint8)
    return bool(ours.shape == theirs.shape and np.array_equal(ours, theirs))


def load() -> str:
    """The 1, 5 and 15 minute load averages."""
    return " ".join(f"{x:.2f}" for x in os.getloadavg())


def main() -> None:
    """Build the reference and the old worktree, run the rounds, print a Markdown table."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--bins", type=int, default=10)
    parser.add_argument("--horizon", type=int, default=20)
    parser.add_argument("--old", default=PREVIOUS)
    parser.add_argument("--simulate", action="store_true")
    args = parser.parse_args()
    started_load, started = load(), datetime.now(UTC)
    demoshape = str(Path(sys.executable).with_name("demoshape"))
    with tempfile.TemporaryDirectory() as tmp:
        work = Path(tmp)
        binary = work / "exact_reference"
        subprocess.run(
            ["cc", "-O2", "-o", str(binary), str(ROOT / "benchmarks/exact_reference.c"), "-lm"],
            check=True,
        )
        reference_input(work / "input.txt", args.bins, args.horizon)
        old = work / "old"
        subprocess.run(
            ["git", "-C", str(ROOT), "worktree", "add", "--detach", str(old), args.old],
            check=True,
            capture_output=True,
        )
        try:
            results = run_rounds(args, work, binary, demoshape, old)
        finally:
            subprocess.run(
                ["git", "-C", str(ROOT), "worktree", "remove", "--force", str(old)], check=True
            )
    report(args, results, started, started_load)


def run_rounds(
    args: argparse.Namespace, work: Path, binary: Path, demoshape: str, old: Path
) -> dict[str, list[tuple[float, float]]]:
    """Every command ``rounds`` times, interleaved; the reference's actions checked once."""
    base = os.environ | {"OMP_NUM_THREADS": "1"}
    envs = {"new": base | {"PYTHONPATH": str(ROOT / "backend")}}
    envs["old"] = base | {"PYTHONPATH": str(old / "backend")}
    solve = [demoshape, "solve", "--bins", str(args.bins), "--horizon", str(args.horizon)]
    commands = {
        "reference": ([str(binary), str(work / "input.txt"), str(work / "actions.bin")], base),
        "new": ([*solve, "--json"], envs["new"]),
        "old": ([*solve, "--json"], envs["old"]),
    }
    results: dict[str, list[tuple[float, float]]] = {name: [] for name in commands}
    for name in ("new simulate", "old simulate") if args.simulate else ():
        results[name] = []
    for round_number in range(args.rounds):
        for name, (command, env) in commands.items():
            seconds, peak, _ = timed(command, env)
            results[name].append((seconds, peak))
            print(f"round {round_number}: {name} {seconds:.2f} s, {peak:.0f} MiB", flush=True)
        for which in ("new", "old") if args.simulate else ():
            with tempfile.TemporaryDirectory() as data:
                env = envs[which] | {"DEMOSHAPE_DATA_DIR": data}
                seconds, peak, _ = timed([demoshape, "simulate", "--json"], env)
            results[f"{which} simulate"].append((seconds, peak))
            print(f"round {round_number}: {which} simulate {seconds:.2f} s", flush=True)
    # The policy is solved by the command, in its environment: OpenBLAS's threads can move a
    # near-tie's rounding, so an in-process solve here could differ from the timed ones.
    policy_file = work / "policy.npz"
    timed([*solve, "--out", str(policy_file)], envs["new"])
    print("reference actions identical:", same_actions(work / "actions.bin", policy_file))
    return results


def report(
    args: argparse.Namespace,
    results: dict[str, list[tuple[float, float]]],
    started: datetime,
    started_load: str,
) -> None:
    """The Markdown table of medians, with the machine and its load."""
    cores = os.cpu_count()
    print(
        f"\n{platform.processor() or platform.machine()}, {cores} cores, python "
        f"{platform.python_version()}; {started:%Y-%m-%d %H:%M} UTC; load before "
        f"{started_load}, after {load()}; N = {args.bins}, T = {args.horizon}"
    )
    reference = statistics.median(s for s, _ in results["reference"])
    print("\n| command | median wall (s) | min (s) | max (s) | x reference | peak RSS (MiB) |")
    print("|---|---|---|---|---|---|")
    for name, runs in results.items():
        times = [s for s, _ in runs]
        median = statistics.median(times)
        print(
            f"| {name} | {median:.2f} | {min(times):.2f} | {max(times):.2f} | "
            f"{median / reference:.2f} | {max(p for _, p in runs):.0f} |"
        )
    print(json.dumps(results))


if __name__ == "__main__":
    main()
