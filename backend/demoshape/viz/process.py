"""The 3D page in a process of its own, next to the study server, on the same database.

Drawing the robot and animating a throw (30 frames a second, forward kinematics whenever the
arm moves) is CPU work in Python: in the server's process it took the GIL that the stations'
requests need, and with 8 stations submitting back to back it doubled their p99. In a child
process it runs on another core and reads the sessions from the database, as the server does.

It listens on an ephemeral loopback port and answers only requests that carry the secret made
here at each start (:mod:`demoshape.viz.gate`); the study server proxies ``/viz/`` to it. The
secret reaches the child over the spawn pipe, so no other user of the machine can read it
from the process list or its environment.
"""

from __future__ import annotations

import multiprocessing
import os
import secrets
import signal
import threading
from dataclasses import dataclass
from multiprocessing.connection import Connection
from pathlib import Path

START_TIMEOUT_S = 60.0
"""How long the server waits for the page's process to import, connect and listen."""
_PARENT_CHECK_S = 0.5
HOST = "127.0.0.1"
"""The page's process listens on loopback only; the study server is its one client."""


@dataclass(frozen=True)
class VizAddress:
    """Where the page's process listens and the secret it wants: all a proxy needs to reach
    it, from the server's process or from any of its workers."""

    url: str
    secret: str


class VizProcess:
    """The 3D page served by a child process; :meth:`stop` ends it.

    The child exits by itself when the server's process is gone, even killed with SIGKILL.
    """

    def __init__(self, database_url: str, data_dir: Path) -> None:
        self.secret = secrets.token_urlsafe(32)
        context = multiprocessing.get_context("spawn")
        receiver, sender = context.Pipe(duplex=False)
        self._process = context.Process(
            target=_serve,
            args=(database_url, str(data_dir), self.secret, os.getpid(), sender),
            name="demoshape-viz",
            daemon=True,
        )
        self._process.start()
        sender.close()
        try:
            if not receiver.poll(START_TIMEOUT_S):
                raise RuntimeError(f"the 3D page did not start within {START_TIMEOUT_S:g} s")
            started, detail = receiver.recv()
        except EOFError:
            started, detail = False, f"its process exited with code {self._process.exitcode}"
        except BaseException:
            self.stop()
            raise
        finally:
            receiver.close()
        if not started:
            self.stop()
            raise RuntimeError(f"the 3D page did not start: {detail}")
        self.port = int(detail)

    @property
    def url(self) -> str:
        """The page's loopback address (it answers only requests carrying :attr:`secret`)."""
        return f"http://{HOST}:{self.port}"

    @property
    def address(self) -> VizAddress:
        """The page's address and secret, for the proxies that reach it."""
        return VizAddress(self.url, self.secret)

    def stop(self) -> None:
        """End the page's process (SIGTERM, then SIGKILL after 5 s)."""
        if self._process.is_alive():
            self._process.terminate()
            self._process.join(timeout=5.0)
        if self._process.is_alive():
            self._process.kill()
            self._process.join(timeout=5.0)


def _serve(database_url: str, data_dir: str, secret: str, parent: int, sender: Connection) -> None:
    """The child: serve the page until SIGTERM or until the parent process is gone."""
    # Ctrl-C in a terminal reaches the whole process group; the server stops this process.
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    stopping = threading.Event()
    signal.signal(signal.SIGTERM, lambda _signal, _frame: stopping.set())
    from demoshape.services.context import context_at
    from demoshape.viz.live import start_viz

    context = context_at(database_url, Path(data_dir))
    try:
        handle = start_viz(context, secret, 0, HOST)
    except Exception as error:  # reported to the server, which fails its start-up with it
        sender.send((False, f"{type(error).__name__}: {error}"))
        context.dispose()
        return
    sender.send((True, handle.port))
    sender.close()
    while not stopping.wait(_PARENT_CHECK_S) and os.getppid() == parent:
        pass
    handle.stop()
    context.dispose()


def start_viz_process(database_url: str, data_dir: Path) -> VizProcess:
    """Start the 3D page in its own process, on a free loopback port, behind a new secret."""
    return VizProcess(database_url, data_dir)
