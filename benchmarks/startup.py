"""How long the ``demoshape`` command takes to start: ``--help``, and ``serve`` until it is healthy.

Each measure is a whole process, as a user or a test fixture meets it: ``demoshape --help``
from spawn to exit, and ``demoshape serve`` (a fresh SQLite file, the 3D page off) from spawn
to its first ``200`` on ``GET /api/health`` (polled every 20 ms), then stopped. Each is run
``--rounds`` times (after one warm-up round, so the files are in the page cache); the table
gives min / median / max in seconds. It also lists which heavy libraries importing
the web app and the command's entry module pulls in.

    PYTHONPATH=backend:benchmarks:tests .venv/bin/python benchmarks/startup.py [--rounds 5] [--json]
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import httpx

from demoshape.client import paths
from support.ports import free_port

COMMAND = [str(Path(sys.executable).parent / "demoshape")]
HEAVY = ("torch", "stable_baselines3", "pybullet", "viser", "gymnasium", "scipy", "scipy.stats")
POLL_S = 0.02
TOKEN = "startup-benchmark-token-of-at-least-32-characters"


def help_seconds() -> float:
    """Wall time of ``demoshape --help``, spawn to exit."""
    started = time.perf_counter()
    subprocess.run([*COMMAND, "--help"], check=True, capture_output=True)
    return time.perf_counter() - started


def serve_seconds(root: Path) -> float:
    """Wall time from spawning ``demoshape serve`` on a fresh SQLite file to its first healthy
    answer; the server is stopped afterwards."""
    port = free_port()
    env = os.environ | {
        "DATABASE_URL": f"sqlite:///{root / f'startup-{port}.db'}",
        "DEMOSHAPE_DATA_DIR": str(root / f"data-{port}"),
        "DEMOSHAPE_API_TOKEN": TOKEN,
        "DEMOSHAPE_ADMIN_PASSWORD": "benchmark password",
        "DEMOSHAPE_VIZ_PORT": "0",
    }
    url = f"http://127.0.0.1:{port}{paths.HEALTH}"
    started = time.perf_counter()
    process = subprocess.Popen(
        [*COMMAND, "serve", "--port", str(port)],
        env=env,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    try:
        while process.poll() is None:
            try:
                if httpx.get(url, timeout=1.0).status_code == 200:
                    return time.perf_counter() - started
            except httpx.TransportError:
                time.sleep(POLL_S)
        raise SystemExit(f"demoshape serve exited with {process.returncode} before it was up")
    finally:
        process.terminate()
        process.wait(timeout=30)


def heavy_modules(module: str) -> list[str]:
    """The heavy libraries (of :data:`HEAVY`) loaded by importing ``module`` in a fresh
    interpreter."""
    code = f"import sys, {module}; print(' '.join(m for m in {HEAVY!r} if m in sys.modules))"
    done = subprocess.run([sys.executable, "-c", code], check=True, capture_output=True, text=True)
    return done.stdout.split()


def _spread(values: list[float]) -> dict[str, float]:
    return {
        "min_s": round(min(values), 2),
        "median_s": round(statistics.median(values), 2),
        "max_s": round(max(values), 2),
    }


def main() -> None:
    """Measure and print the table (or JSON)."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=5)
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as folder:
        root = Path(folder)
        help_seconds(), serve_seconds(root)  # warm-up: the files into the page cache
        result = {
            "help": _spread([help_seconds() for _ in range(args.rounds)]),
            "serve": _spread([serve_seconds(root) for _ in range(args.rounds)]),
            "heavy": {m: heavy_modules(m) for m in ("demoshape.web.app", "demoshape.cli")},
        }
    if args.json:
        print(json.dumps(result, indent=2))
        return
    print("| measure | min / median / max |")
    print("|---|---|")
    for name, label in (("help", "`demoshape --help`"), ("serve", "`demoshape serve` to healthy")):
        t = result[name]
        print(f"| {label} | {t['min_s']} / {t['median_s']} / {t['max_s']} s |")
    for module, loaded in result["heavy"].items():
        print(f"importing {module} loads: {', '.join(loaded) or 'none of them'}")


if __name__ == "__main__":
    main()
