"""A 17-participant simulated study end to end, through a real uvicorn server (time).

Starts ``demoshape.web.server.serve`` in a child process on a fresh SQLite file on a free
loopback port (the 3D page off), then runs ``simulate-study`` against it: every participant's
whole session (familiarisation, both conditions and both tasks of ``paper-ballthrow``, the
questionnaire) over the REST API, each throw a simulated teacher's pybullet throw sent with its
trajectories, then the export and the analysis. Prints one JSON object (timings, counts and
the analysis table's numbers) and the table on stderr.

    .venv/bin/python benchmarks/simulated_study.py [--participants 17] [--seed 0]
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import socket
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

import httpx

from demoshape.sim.study_runner import render_table, run_simulated_study

TOKEN = "benchmark-token-simulated-study"


def _free_port() -> int:
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        return int(sock.getsockname()[1])


def _start_server(root: Path) -> tuple[subprocess.Popen[bytes], str]:
    port = _free_port()
    env = os.environ | {
        "DATABASE_URL": f"sqlite:///{root / 'demoshape.db'}",
        "DEMOSHAPE_DATA_DIR": str(root / "data"),
        "DEMOSHAPE_API_TOKEN": TOKEN,
        "DEMOSHAPE_ADMIN_PASSWORD": "benchmark password",
        "DEMOSHAPE_VIZ_PORT": "0",
    }
    code = f"from demoshape.web.server import serve; serve('127.0.0.1', {port})"
    log = (root / "server.log").open("ab")
    process = subprocess.Popen([sys.executable, "-c", code], env=env, stdout=log, stderr=log)
    url = f"http://127.0.0.1:{port}"
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline:
        if process.poll() is not None:
            raise RuntimeError((root / "server.log").read_text())
        try:
            if httpx.get(f"{url}/api/health", timeout=1.0).status_code == 200:
                return process, url
        except httpx.TransportError:
            time.sleep(0.1)
    process.kill()
    raise TimeoutError("the server did not start")


def main() -> None:
    """Run the study and print the timings."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--participants", type=int, default=17)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        process, url = _start_server(Path(tmp))
        try:
            result = run_simulated_study(url, TOKEN, args.participants, args.seed)
        finally:
            process.terminate()
            process.wait(timeout=10)
    throws = int(result["demonstrations_submitted"])
    tasks: dict[str, Any] = result["analysis"]["tasks"]
    summary = {
        "machine": f"{platform.machine()}, {os.cpu_count()} cores",
        "python": platform.python_version(),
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
