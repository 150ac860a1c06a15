"""A real uvicorn server in a subprocess on a free loopback port: the tests' and the benchmarks'.

``demoshape.web.server.serve`` in a child process, its database (by default a fresh SQLite file)
and its data and log (``server.log``, one line per request: a file, since nobody reads a pipe
while it runs) under one folder, :data:`~support.api.TOKEN` accepted as an API token. The same
launcher serves both, so a benchmark measures the server the tests prove.
"""

from __future__ import annotations

import os
import re
import signal
import ssl
import subprocess
import sys
import threading
import time
from collections.abc import Callable, Iterator
from concurrent.futures import ThreadPoolExecutor
from contextlib import contextmanager
from pathlib import Path

import httpx

from demoshape.client import paths
from support.api import TOKEN
from support.ports import free_port


class Server:
    """``demoshape.web.server.serve`` in a child process, with its files under ``root``.

    Its database is ``database_url``, by default a SQLite file under ``root``; the 3D page is on
    when ``viz_port`` is not 0 (``None``: as the environment sets it, on by default). With ``tls``
    (a PEM certificate and its key) it serves HTTPS, and :attr:`verify` trusts that certificate.
    ``env`` adds to its environment. With ``workers`` above 1 it serves from that many worker
    processes (PostgreSQL only).
    """

    def __init__(
        self,
        root: Path,
        database_url: str | None = None,
        viz_port: int | None = 0,
        tls: tuple[Path, Path] | None = None,
        env: dict[str, str] | None = None,
        workers: int = 1,
    ) -> None:
        self.root = root
        self.workers = workers
        self.env = env or {}
        self.database_url = database_url or f"sqlite:///{root / 'demoshape.db'}"
        self.viz_port = viz_port
        self.tls = tls
        self.port = free_port()
        self.url = f"{'https' if tls else 'http'}://127.0.0.1:{self.port}"
        self.verify: ssl.SSLContext | bool = (
            ssl.create_default_context(cafile=str(tls[0])) if tls else True
        )
        self.process: subprocess.Popen[bytes] | None = None
        self._started_at = 0

    def start(self, timeout: float | None = None) -> None:
        """Start the server and wait until its health check answers 200.

        A start takes 7-13 s on a 2-core machine under a load of 5 (the imports of torch and
        pybullet dominate); the bound (120 s, and 240 s more for each further worker, which
        imports the app itself) leaves room for a loaded CI run, and a server that exits is
        reported at once.
        """
        timeout = 120.0 * (2 * self.workers - 1) if timeout is None else timeout
        env = os.environ | {
            "DATABASE_URL": self.database_url,
            "DEMOSHAPE_DATA_DIR": str(self.root / "data"),
            "DEMOSHAPE_API_TOKEN": TOKEN,
            "DEMOSHAPE_ADMIN_PASSWORD": "correct horse battery",
        }
        if self.viz_port is not None:
            env["DEMOSHAPE_VIZ_PORT"] = str(self.viz_port)
        env |= self.env
        files = f", {str(self.tls[0])!r}, {str(self.tls[1])!r}" if self.tls else ""
        files = files or ", None, None"
        code = (
            "from demoshape.web.server import serve; "
            f"serve('127.0.0.1', {self.port}{files}, workers={self.workers})"
        )
        with (self.root / "server.log").open("ab") as log:
            self._started_at = log.tell()
            self.process = subprocess.Popen(
                [sys.executable, "-c", code], env=env, stdout=log, stderr=log
            )
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            if self.process.poll() is not None:
                raise RuntimeError((self.root / "server.log").read_text())
            try:
                health = httpx.get(f"{self.url}{paths.HEALTH}", timeout=1.0, verify=self.verify)
                logged = len(self.worker_pids()) == (self.workers if self.workers > 1 else 0)
                if health.status_code == 200 and logged:
                    return
            except httpx.TransportError:
                pass
            time.sleep(0.1)
        self.kill()  # its workers die with it
        raise TimeoutError("the server did not start")

    def log_size(self) -> int:
        """How many bytes the server's log holds now (where :meth:`log_since` starts)."""
        path = self.root / "server.log"
        return path.stat().st_size if path.exists() else 0

    def log_since(self, offset: int) -> str:
        """What the server logged after the log held ``offset`` bytes."""
        with (self.root / "server.log").open("rb") as log:
            log.seek(offset)
            return log.read().decode(errors="replace")

    def viz_process_port(self) -> int:
        """The loopback port of the 3D page's process, as the server's log names it."""
        log = (self.root / "server.log").read_text()
        found = re.search(r"its process on http://127\.0\.0\.1:(\d+)", log)
        assert found is not None, log
        return int(found.group(1))

    def worker_pids(self) -> list[int]:
        """The worker processes' ids, as the server's log names them since its last start
        (none with 1 worker)."""
        with (self.root / "server.log").open("rb") as log:
            log.seek(self._started_at)
            text = log.read().decode(errors="replace")
        return [int(pid) for pid in re.findall(r"worker \d+ of \d+ \(pid (\d+)\)", text)]

    def pids(self) -> list[int]:
        """The server's process id and its workers' (the processes whose CPU it uses)."""
        assert self.process is not None, "the server is not running"
        return [self.process.pid, *self.worker_pids()]

    def kill(self) -> None:
        """SIGKILL the server (no clean shutdown) and reap it; its workers, which the kernel
        then sends SIGTERM, are waited for too, so that none of them answers on the port for
        the next :meth:`start`."""
        if self.process is not None and self.process.poll() is None:
            workers = self.worker_pids()
            self.process.send_signal(signal.SIGKILL)
            self.process.wait(timeout=10)
            _wait_gone(workers)
        self.process = None

    def stop(self) -> None:
        """Stop the server cleanly."""
        if self.process is not None and self.process.poll() is None:
            self.process.terminate()
            self.process.wait(timeout=30)
        self.process = None


@contextmanager
def running_server(
    root: Path, database_url: str | None = None, *, viz_port: int | None = 0, workers: int = 1
) -> Iterator[Server]:
    """A :class:`Server` started on ``database_url`` (default: a SQLite file under ``root``),
    stopped cleanly (SIGTERM) when the block ends."""
    running = Server(root, database_url, viz_port=viz_port, workers=workers)
    running.start()
    try:
        yield running
    finally:
        running.stop()


def race(calls: list[Callable[[], httpx.Response]]) -> list[httpx.Response]:
    """Run ``calls`` at once: every thread waits at a barrier, then sends."""
    barrier = threading.Barrier(len(calls))

    def run(call: Callable[[], httpx.Response]) -> httpx.Response:
        barrier.wait()
        return call()

    with ThreadPoolExecutor(len(calls)) as pool:
        return list(pool.map(run, calls))


def _wait_gone(pids: list[int], timeout_s: float = 30.0) -> None:
    """Wait until none of ``pids`` (processes not ours to reap) exists any more."""
    deadline = time.monotonic() + timeout_s
    for pid in pids:
        while Path(f"/proc/{pid}").exists() and _state(pid) != "Z":
            assert time.monotonic() < deadline, f"worker {pid} outlived its server"
            time.sleep(0.05)


def _state(pid: int) -> str:
    try:
        return Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except (FileNotFoundError, IndexError):
        return "Z"
