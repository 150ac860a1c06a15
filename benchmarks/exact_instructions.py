"""Instructions the exact solver executes beside the C reference and a previous solver.

Wall times on a shared machine move with the load; instruction counts do not. Each command runs
under ``valgrind --tool=callgrind`` (every thread counted, one at a time):

* ``reference``: ``exact_reference.c`` (single-thread backward induction in C, ``cc -O2``), the
  whole program;
* ``new`` and ``old``: ``solve`` of the uniform target at sigma_d = 0.5 from this checkout and
  from a detached git worktree of ``--old``, counted as the difference between a process that
  imports, builds the problem and solves and one that imports and builds the problem only, so
  that the interpreter's start and imports are left out.

Under valgrind OpenBLAS may pick another kernel than on the bare machine (valgrind hides
AVX-512); the counts are of that kernel.

    PYTHONPATH=backend:benchmarks:tests nice -n 19 .venv/bin/python \
        benchmarks/exact_instructions.py --bins 8 --horizon 14 --old COMMIT
"""

from __future__ import annotations

import argparse
import os
import re
import subprocess
import sys
import tempfile
from collections.abc import Sequence
from datetime import UTC, datetime
from pathlib import Path

from exact_speed import PREVIOUS, ROOT, load, reference_input

PROBLEM = (
    "from demoshape.core.targets import largest_remainder, uniform\n"
    "from demoshape.planning.exact import solve\n"
    "from demoshape.planning.problem import CollectionProblem\n"
    "counts = tuple(int(c) for c in largest_remainder(uniform({bins}), {horizon}))\n"
    "problem = CollectionProblem(counts, 0.5)\n"
    "problem.transitions\n"
)


def instructions(command: Sequence[str], env: dict[str, str], work: Path) -> int:
    """Instructions callgrind counts for ``command`` (all its threads)."""
    result = subprocess.run(
        [
            "valgrind",
            "--tool=callgrind",
            f"--callgrind-out-file={work / 'callgrind.out'}",
            *command,
        ],
        env=env,
        capture_output=True,
        text=True,
        check=True,
    )
    found = re.search(r"Collected : (\d+)", result.stderr)
    if found is None:
        raise RuntimeError(f"no instruction count from callgrind: {result.stderr[-500:]}")
    return int(found.group(1))


def solve_instructions(backend: Path, bins: int, horizon: int, work: Path) -> int:
    """Instructions of one solve: importing and solving, less importing alone."""
    env = os.environ | {"PYTHONPATH": str(backend), "OPENBLAS_NUM_THREADS": "1"}
    setup = PROBLEM.format(bins=bins, horizon=horizon)
    solved = instructions([sys.executable, "-c", setup + "solve(problem, 'deviation')"], env, work)
    return solved - instructions([sys.executable, "-c", setup], env, work)


def main() -> None:
    """Count the reference, the new and the old solver; print a Markdown table."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--bins", type=int, default=8)
    parser.add_argument("--horizon", type=int, default=14)
    parser.add_argument("--old", default=PREVIOUS)
    args = parser.parse_args()
    started, started_load = datetime.now(UTC), load()
    counts: dict[str, int] = {}
    with tempfile.TemporaryDirectory() as tmp:
        work = Path(tmp)
        binary = work / "exact_reference"
        source = ROOT / "benchmarks/exact_reference.c"
        subprocess.run(["cc", "-O2", "-o", str(binary), str(source), "-lm"], check=True)
        reference_input(work / "input.txt", args.bins, args.horizon)
        command = [str(binary), str(work / "input.txt")]
        counts["reference"] = instructions(command, dict(os.environ), work)
        counts["new"] = solve_instructions(ROOT / "backend", args.bins, args.horizon, work)
        old = work / "old"
        subprocess.run(
            ["git", "-C", str(ROOT), "worktree", "add", "--detach", str(old), args.old],
            check=True,
            capture_output=True,
        )
        try:
            counts["old"] = solve_instructions(old / "backend", args.bins, args.horizon, work)
        finally:
            subprocess.run(
                ["git", "-C", str(ROOT), "worktree", "remove", "--force", str(old)], check=True
            )
    print(
        f"{started:%Y-%m-%d %H:%M} UTC; load before {started_load}, after {load()}; "
        f"N = {args.bins}, T = {args.horizon}, old = {args.old}"
    )
    print("\n| command | instructions (10^6) | x reference |")
    print("|---|---|---|")
    for name, count in counts.items():
        print(f"| {name} | {count / 1e6:,.1f} | {count / counts['reference']:.3f} |")


if __name__ == "__main__":
    main()
