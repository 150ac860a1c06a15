"""The study server in a child process on a free loopback port, as the benchmarks run it.

``demoshape.web.server.serve`` on a database (by default a fresh SQLite file under the run's
folder), with its data and its log (``server.log``, one line per request: a file, since nobody
reads a pipe while it runs) under that folder, and ``TOKEN`` accepted as an API token. With
``workers`` above 1 it is ``serve --workers``: the CPU measures then add up the parent and its
workers (:func:`server_pids`).
"""

from __future__ import annotations

import os
import re
import socket
import subprocess
import sys
import time
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

import httpx

from demoshape.client import paths

TOKEN = "benchmark-token"
START_TIMEOUT_S = 120.0


def free_port() -> int:
    """A loopback port nobody listens on right now."""
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        return int(sock.getsockname()[1])


@contextmanager
def running_server(
    root: Path, database_url: str | None = None, *, viz: bool = False, workers: int = 1
) -> Iterator[tuple[int, subprocess.Popen[bytes]]]:
    """The server's port and process while it runs; stopped (SIGTERM) afterwards.

    ``viz`` keeps the 3D page as the environment sets it (on, by default); otherwise it is off.
    """
    port = free_port()
    env = os.environ | {
        "DATABASE_URL": database_url or f"sqlite:///{root / 'demoshape.db'}",
        "DEMOSHAPE_DATA_DIR": str(root / "data"),
        "DEMOSHAPE_API_TOKEN": TOKEN,
        "DEMOSHAPE_ADMIN_PASSWORD": "benchmark password",
    }
    if not viz:
        env["DEMOSHAPE_VIZ_PORT"] = "0"
    code = f"from demoshape.web.server import serve; serve('127.0.0.1', {port}, workers={workers})"
    log_path = root / "server.log"
    with log_path.open("ab") as log:
        process = subprocess.Popen([sys.executable, "-c", code], env=env, stdout=log, stderr=log)
    try:
        # Each worker imports the app itself: on a loaded machine that takes minutes.
        _wait_until_up(port, process, log_path, START_TIMEOUT_S * (1 + 2 * (workers - 1)))
        yield port, process
    finally:
        process.terminate()
        process.wait(timeout=30)


def _wait_until_up(
    port: int, process: subprocess.Popen[bytes], log: Path, timeout_s: float
) -> None:
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        if process.poll() is not None:
            break
        try:
            url = f"http://127.0.0.1:{port}{paths.HEALTH}"
            if httpx.get(url, timeout=1.0).status_code == 200:
                return
        except httpx.TransportError:
            time.sleep(0.1)
    raise SystemExit(f"the server did not start:\n{log.read_text()[-2000:]}")


def server_pids(root: Path, pid: int) -> list[int]:
    """The server's process ``pid`` and the workers its log (under ``root``) names."""
    log = (root / "server.log").read_text(errors="replace")
    return [pid, *(int(p) for p in re.findall(r"worker \d+ of \d+ \(pid (\d+)\)", log))]


def cpu_seconds(pids: list[int]) -> float:
    """CPU seconds (user and system) processes ``pids`` have used."""
    ticks = 0
    for pid in pids:
        fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
        ticks += int(fields[11]) + int(fields[12])
    return ticks / os.sysconf("SC_CLK_TCK")


def run_queue_seconds(pids: list[int]) -> float:
    """Time the processes' threads spent runnable but waiting for a CPU (Linux schedstat)."""
    total = 0
    for pid in pids:
        for task in Path(f"/proc/{pid}/task").iterdir():
            try:
                total += int((task / "schedstat").read_text().split()[1])
            except (FileNotFoundError, IndexError, ValueError):
                continue  # a thread that ended, or no schedstat on this kernel
    return total / 1e9
