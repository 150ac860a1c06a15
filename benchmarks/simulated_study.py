"""A 17-participant simulated study end to end, through a real uvicorn server (time).

Starts ``demoshape.web.server.serve`` in a child process on a fresh SQLite file on a free
loopback port (the 3D page off), then runs ``simulate-study`` against it: every participant's
whole session (familiarisation, both conditions and both tasks of ``paper-ballthrow``, the
questionnaire) over the REST API, each throw a simulated teacher's pybullet throw sent with its
trajectories, then the export and the analysis. Prints one JSON object (timings, counts and
the analysis table's numbers) and the table on stderr.

    PYTHONPATH=backend:benchmarks:tests .venv/bin/python benchmarks/simulated_study.py \
        [--participants 17] [--seed 0]
        [--protocol paper-ballthrow-2d]

The wall time includes the creation of the study: for ``paper-ballthrow-2d`` its 3 x 3 exact
policy is solved in the background on the server while the creation is asked again.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import sys
import tempfile
from pathlib import Path
from typing import Any

from demoshape.experiments.simulated_study import run_simulated_study
from demoshape.experiments.simulated_study_report import render_table
from support.api import TOKEN
from support.server import running_server


def main() -> None:
    """Run the study and print the timings."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--participants", type=int, default=17)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--protocol", default="paper-ballthrow")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp, running_server(Path(tmp)) as server:
        url = server.url
        result = run_simulated_study(url, TOKEN, args.participants, args.seed, preset=args.protocol)
    throws = int(result["demonstrations_submitted"])
    tasks: dict[str, Any] = result["analysis"]["tasks"]
    summary = {
        "machine": f"{platform.machine()}, {os.cpu_count()} cores",
        "python": platform.python_version(),
        "protocol": args.protocol,
        "participants": args.participants,
        "seed": args.seed,
        "throws_submitted": throws,
        "throws_in_export": result["demonstrations_in_export"],
        "seconds": round(float(result["seconds"]), 2),
        "throws_per_s": round(throws / float(result["seconds"]), 1),
        "e_dev": {
            task: {
                "natural": a["summaries"]["natural"],
                "active": a["summaries"]["active"],
                "comparison": a["comparison"],
            }
            for task, a in tasks.items()
        },
    }
    print(render_table(result), file=sys.stderr)
    print(json.dumps(summary, indent=2))


if __name__ == "__main__":
    main()
