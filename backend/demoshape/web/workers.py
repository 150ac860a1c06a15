"""``serve --workers K``: a parent process and K worker processes serving one listening socket.

The design and its trade-offs: ``docs/design/web-workers.md``.
"""

from __future__ import annotations

import ctypes
import multiprocessing
import os
import signal
import socket
import sys
from dataclasses import dataclass
from multiprocessing.connection import wait
from multiprocessing.process import BaseProcess
from pathlib import Path
from types import FrameType

import uvicorn

from demoshape.services import backups
from demoshape.services.context import context_for
from demoshape.services.startup import prepare
from demoshape.settings import Settings
from demoshape.station import attachment
from demoshape.station.desk import LocalDesk
from demoshape.station.link import DeskHost, LinkAddress
from demoshape.viz.process import VizAddress, start_viz_process
from demoshape.web.app import WorkerOf, announce, create_app

_PR_SET_PDEATHSIG = 1
_BACKLOG = 2048
_STOP_S = 15.0
"""How long a worker may take to finish its requests after SIGTERM before it is killed."""
_WATCH_S = 0.5


@dataclass(frozen=True)
class WorkerPlan:
    """What a worker is told over the spawn pipe: its parent, the 3D page, the robot's desk,
    the TLS files."""

    parent: int
    viz: VizAddress | None
    robot: LinkAddress
    ssl_certfile: Path | None
    ssl_keyfile: Path | None


def die_with_parent(parent: int) -> None:
    """Have the kernel send SIGTERM to this process when ``parent`` exits (exit at once if it
    already has)."""
    libc = ctypes.CDLL(None, use_errno=True)
    if libc.prctl(_PR_SET_PDEATHSIG, signal.SIGTERM, 0, 0, 0) != 0:
        raise OSError(ctypes.get_errno(), "prctl(PR_SET_PDEATHSIG) failed")
    if os.getppid() != parent:  # the parent died before prctl: no signal will come
        os._exit(0)


def _work(sock: socket.socket, plan: WorkerPlan) -> None:
    """A worker: serve the app on the parent's socket until SIGTERM or the parent's death."""
    die_with_parent(plan.parent)
    app = create_app(Settings(), WorkerOf(plan.viz, plan.robot))
    config = uvicorn.Config(
        app,
        log_level="warning",
        access_log=False,
        loop="asyncio",
        ssl_certfile=plan.ssl_certfile,
        ssl_keyfile=plan.ssl_keyfile,
        timeout_graceful_shutdown=int(_STOP_S) - 5,
    )
    server = uvicorn.Server(config)
    server.run(sockets=[sock])


def listening_socket(host: str, port: int) -> socket.socket:
    """A TCP socket bound to ``host:port`` and listening, which child processes can inherit.

    Made with the protocol named (``IPPROTO_TCP``): asyncio sets ``TCP_NODELAY`` on the
    connections a socket accepts only when its protocol says TCP, and without it a response
    written in two parts waited for the client's delayed ACK (about 40 ms a request).
    """
    family = socket.AF_INET6 if ":" in host else socket.AF_INET
    sock = socket.socket(family, socket.SOCK_STREAM, socket.IPPROTO_TCP)
    sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
    try:
        sock.bind((host, port))
        sock.listen(_BACKLOG)
    except OSError:
        sock.close()
        raise
    sock.set_inheritable(True)
    return sock


def _stop(processes: list[BaseProcess]) -> None:
    """SIGTERM every live worker, then SIGKILL those still alive after :data:`_STOP_S`."""
    for process in processes:
        if process.is_alive():
            process.terminate()
    for process in processes:
        process.join(_STOP_S)
        if process.is_alive():
            process.kill()
            process.join(5.0)


def _supervise(processes: list[BaseProcess]) -> int:
    """Wait until SIGTERM or SIGINT (0) or until a worker exits (1)."""
    stopping: list[int] = []

    def on_signal(number: int, _frame: FrameType | None) -> None:
        stopping.append(number)

    for number in (signal.SIGTERM, signal.SIGINT):
        signal.signal(number, on_signal)
    while not stopping:
        ended = wait([p.sentinel for p in processes], timeout=_WATCH_S)
        # Ctrl-C in a terminal reaches the workers too: their exit is then no failure.
        for process in [] if stopping else processes:
            if process.sentinel in ended:
                print(
                    f"demoshape: worker {process.pid} exited with code {process.exitcode}; "
                    "stopping the server",
                    file=sys.stderr,
                    flush=True,
                )
                return 1
    return 0


def serve_workers(
    settings: Settings,
    host: str,
    port: int,
    workers: int,
    tls: tuple[Path, Path] | None = None,
) -> int:
    """Start up once, then serve ``host:port`` from ``workers`` processes until SIGTERM or
    SIGINT; the exit code: 0 when stopped, 1 when a worker exited by itself."""
    context = context_for(settings)
    try:
        announce(prepare(settings, context))
    finally:
        context.dispose()
    sock = listening_socket(host, port)
    schedule = backups.scheduler(settings)
    if schedule is not None:
        schedule.start()
    desk = LocalDesk(attachment.connector(settings))
    attachment.attach_from_settings(desk, settings)
    host_of_desk = DeskHost(desk)  # after the attach: it tells the workers whether there is one
    viz = None
    processes: list[BaseProcess] = []
    try:
        host_of_desk.start()
        if settings.viz_port:
            viz = start_viz_process(settings.database_url, settings.data_dir)
            print(f"demoshape: 3D page at /viz/ (its process on {viz.url})", flush=True)
        plan = WorkerPlan(
            os.getpid(),
            None if viz is None else viz.address,
            host_of_desk.address,
            None if tls is None else tls[0],
            None if tls is None else tls[1],
        )
        spawn = multiprocessing.get_context("spawn")
        for index in range(workers):
            process = spawn.Process(target=_work, args=(sock, plan), name=f"demoshape-{index}")
            process.start()
            processes.append(process)
            print(f"demoshape: worker {index + 1} of {workers} (pid {process.pid})", flush=True)
        return _supervise(processes)
    finally:
        _stop(processes)
        sock.close()
        host_of_desk.stop()
        desk.close()
        if viz is not None:
            viz.stop()
        if schedule is not None:
            schedule.stop()
