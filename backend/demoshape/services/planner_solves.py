"""Exact policies too large for a request, solved on a background thread of a server process.

A study whose exact policy is not on disk and is more work than a request may do
(``planners.MAX_EXACT_WORK``) is stored at once with its policy's row in ``planner_solves``
(:mod:`demoshape.store.planner_solves`), and the process that stored it wakes its solver. Each
server process has one solver thread, at the lowest priority the system gives a thread, which
takes the rows nobody is solving one at a time, so a burst of creations costs one core at most
per process; the thread ends when no row is left, and the next request starts it again. A
server's start-up frees the rows of its previous run (a restart while solving resumes) and
each process starts its solver once it serves. Before solving, the solver takes the policy
file's lock (:func:`~demoshape.planning.files.file_lock`): a command solving the same file
beside the server finishes it first, and the solver then finds it on disk instead of solving
it again. The price: the server's process carries a solve's memory meanwhile (under 300 MiB
for the 3 x 3 grid with T = 18, docs/benchmarks.md), and a row whose end cannot be recorded
(the database gone meanwhile) stays ``solving`` until the next start-up.
"""

from __future__ import annotations

import contextlib
import os
import socket
import sys
import threading
from collections.abc import Callable
from datetime import datetime
from pathlib import Path

from demoshape.planning.cache import valid_policy
from demoshape.planning.exact import solve
from demoshape.planning.files import file_lock
from demoshape.planning.problem import CollectionProblem
from demoshape.store import planner_solves as rows
from demoshape.store.database import Database
from demoshape.store.planner_solves import SolveRow
from demoshape.study.planner_state import PlannerStatus


def status_of(row: SolveRow) -> PlannerStatus:
    """What a policy's row says about its planner."""
    if row.state == rows.SOLVING:
        return PlannerStatus("solving", "the exact policy is being solved off the request path")
    if row.state == rows.FAILED:
        return PlannerStatus("failed", row.detail or "the solve failed")
    return PlannerStatus("ready")


class PlannerSolver:
    """This process's solver of the rows of ``planner_solves``, writing into ``cache_dir``."""

    def __init__(self, database: Database, cache_dir: Path, clock: Callable[[], datetime]) -> None:
        self.database = database
        self.cache_dir = cache_dir
        self.clock = clock
        self.name = f"{socket.gethostname()}:{os.getpid()}:{id(self):x}"[:100]
        self._lock = threading.Lock()
        self._thread: threading.Thread | None = None
        self._more = False

    def wake(self) -> None:
        """Look for rows to solve, on the solver thread (started unless it runs)."""
        with self._lock:
            self._more = True
            if self._thread is None:
                self._thread = threading.Thread(
                    target=self._run, name="planner-solver", daemon=True
                )
                self._thread.start()

    def wait(self, timeout_s: float | None = None) -> bool:
        """Wait until the solver thread has nothing left to solve; False on a timeout."""
        with self._lock:
            thread = self._thread
        if thread is not None:
            thread.join(timeout_s)
            return not thread.is_alive()
        return True

    def _run(self) -> None:
        with contextlib.suppress(OSError, AttributeError):
            # Linux gives each thread its own nice value: requests keep the priority they had.
            os.setpriority(os.PRIO_PROCESS, threading.get_native_id(), 19)
        while True:
            with self._lock:
                self._more = False
            try:
                with self.database.writing() as session:
                    row = rows.take_next(session, self.name)
                if row is not None:
                    self._solve(row)
                    continue
            except Exception as exc:  # the thread must end in a known state
                print(f"demoshape: the planner solver stopped: {exc}", file=sys.stderr, flush=True)
            with self._lock:
                if not self._more:
                    self._thread = None
                    return

    def _solve(self, row: SolveRow) -> None:
        """Solve ``row``'s policy into its file (unless it is there already) and say how it went."""
        checksum = failure = None
        try:
            problem = CollectionProblem.from_description(row.problem)
            path = self.cache_dir / f"{row.policy}.npz"
            with file_lock(path):
                found = valid_policy(path, problem, row.objective)
                checksum = (
                    found.checksum()
                    if found is not None
                    else solve(problem, row.objective).save(path)
                )
        except Exception as exc:  # any failure is the solve's, shown to users
            failure = f"{type(exc).__name__}: {exc}" if str(exc) else type(exc).__name__
        with self.database.writing() as session:
            rows.finish(session, row.policy, self.name, self.clock(), checksum, failure)
