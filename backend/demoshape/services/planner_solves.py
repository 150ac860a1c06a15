"""Exact policies over a grid too large to solve in a request, solved on a background thread.

Creating a study over two features whose exact policy is not on disk yet and whose solve is
more work than a request may do (``planners.MAX_EXACT_WORK``) starts the solve on a daemon
thread, at the lowest priority the system gives a thread, and is answered 503 with
``Retry-After`` until the policy file is written; the creation that follows loads it. One solve
runs at a time, so a burst of creations costs one core at most. The price: the server's process
carries the solve's memory meanwhile (under 300 MiB for the 3 x 3 grid with T = 18,
docs/benchmarks.md) and a restart in the middle of a solve starts it again.
"""

from __future__ import annotations

import contextlib
import os
import threading
from pathlib import Path

from demoshape.planning.exact import Objective, solve
from demoshape.planning.problem import CollectionProblem

RETRY_AFTER_S = 5
"""What a refused creation tells the client to wait before it asks again."""


class BackgroundSolves:
    """The solve under way (at most one) and the last failure of each policy file."""

    def __init__(self) -> None:
        self._lock = threading.Lock()
        self._running: tuple[Path, threading.Thread] | None = None
        self._failures: dict[Path, str] = {}

    def start(self, problem: CollectionProblem, objective: Objective, path: Path) -> str:
        """Start solving ``problem`` into ``path`` unless a solve is under way; says which
        solve is running (this one, or another), or how the last try of this one failed."""
        with self._lock:
            if self._running is not None and self._running[1].is_alive():
                running = self._running[0]
                return "being solved" if running == path else "waiting for another solve"
            failure = self._failures.pop(path, None)
            thread = threading.Thread(
                target=self._solve, args=(problem, objective, path), daemon=True
            )
            self._running = (path, thread)
            thread.start()
        return "being solved" if failure is None else f"being solved again ({failure})"

    def wait(self, timeout_s: float | None = None) -> None:
        """Wait for the solve under way, if any (for a command that ends with it)."""
        with self._lock:
            running = self._running
        if running is not None:
            running[1].join(timeout_s)

    def _solve(self, problem: CollectionProblem, objective: Objective, path: Path) -> None:
        with contextlib.suppress(OSError, AttributeError):
            # Linux gives each thread its own nice value: requests keep the priority they had.
            os.setpriority(os.PRIO_PROCESS, threading.get_native_id(), 19)
        try:
            solve(problem, objective).save(path)
        except (OSError, ValueError, MemoryError) as exc:
            with self._lock:
                self._failures[path] = f"the last solve failed: {exc}"
