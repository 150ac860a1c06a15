"""The in-silico Q2 experiment (``demoshape experiment bc``) at full size: wall time and table.

Runs :func:`demoshape.experiments.bc_experiment.run_experiment` for one task with the paper's
sizes (17 teachers x 12 demonstrations per condition, BC 300 epochs) over ``--seeds`` seeds,
one after the other in this process. Prints one JSON object (machine, load averages before and
after, wall time, per-seed timings, the over-seed spread) and the Markdown table on stderr;
``--report DIR`` also writes the report and its figure, ``--out FILE`` the whole result.

    PYTHONPATH=backend:benchmarks:tests .venv/bin/python benchmarks/bc_experiment.py \
        --task forward [--seeds 5] [--workers 2]
        [--report DIR] [--out FILE]
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import sys
import time
from datetime import UTC, datetime
from pathlib import Path

import torch

from demoshape.analysis.bc_experiment_figure import bc_experiment_figure
from demoshape.analysis.bc_experiment_stats import render_report, table_lines
from demoshape.experiments.bc_experiment import ExperimentSettings, run_experiment
from demoshape.sim.population import PAPER_POPULATIONS


def main() -> None:
    """Run the experiment and print the measurements."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--task", default="forward")
    parser.add_argument("--seeds", type=int, default=5)
    parser.add_argument("--teachers", type=int, default=17)
    parser.add_argument("--epochs", type=int, default=300)
    parser.add_argument("--workers", type=int, default=1)
    parser.add_argument("--report", type=Path)
    parser.add_argument("--out", type=Path)
    args = parser.parse_args()
    settings = ExperimentSettings(
        task=args.task,
        seeds=tuple(range(args.seeds)),
        teachers=args.teachers,
        epochs=args.epochs,
        workers=args.workers,
    )
    load_before = os.getloadavg()
    started_at = datetime.now(UTC)
    started = time.perf_counter()
    result = run_experiment(
        PAPER_POPULATIONS[args.task], settings, lambda line: print(line, file=sys.stderr)
    )
    wall = time.perf_counter() - started
    if args.report is not None:
        args.report.mkdir(parents=True, exist_ok=True)
        figure = bc_experiment_figure(result, args.report / "e_dist.png")
        text = render_report(result) + f"\n![e_dist per seed]({figure.name})\n"
        (args.report / "report.md").write_text(text, encoding="utf-8")
    if args.out is not None:
        args.out.write_text(json.dumps(result, indent=2) + "\n", encoding="utf-8")
    summary = {
        "machine": f"{platform.machine()}, {os.cpu_count()} cores",
        "python": platform.python_version(),
        "torch": torch.__version__,
        "started": started_at.isoformat(timespec="seconds"),
        "load_average_before": [round(v, 2) for v in load_before],
        "load_average_after": [round(v, 2) for v in os.getloadavg()],
        "wall_seconds": round(wall, 1),
        "task": args.task,
        "seeds": args.seeds,
        "workers": args.workers,
        "per_seed_seconds": [
            {k: round(v, 1) for k, v in s["seconds"].items()} for s in result["per_seed"]
        ],
        "e_dev": [s["e_dev"] for s in result["per_seed"]],
        "over_seeds": result["over_seeds"],
    }
    print(json.dumps(summary, indent=2))
    print("\n".join(table_lines(result)), file=sys.stderr)


if __name__ == "__main__":
    main()
