"""The simulated Pepper as a separate process (``demoshape robot simulate``), reached over qi.

The tests talk to it only through qi: the adapter under test, and a session of their own for
the test service (``DemoshapeSimulation``) and for reading ALMotion behind the adapter's back.
"""

from __future__ import annotations

import json
import subprocess
import sys
import threading
import time
from collections.abc import Callable
from typing import Any

from demoshape.robot.qi_runtime import new_session

START_TIMEOUT_S = 60.0


def wait_for(condition: Callable[[], bool], timeout_s: float = 10.0) -> float:
    """Seconds until ``condition()`` holds; AssertionError after ``timeout_s``."""
    started = time.monotonic()
    while not condition():
        if time.monotonic() - started > timeout_s:
            raise AssertionError(f"not within {timeout_s} s")
        time.sleep(0.005)
    return time.monotonic() - started


def move_under_way(
    move: Callable[[], object], robot: SimulatedRobot, error: type[BaseException]
) -> tuple[threading.Thread, list[BaseException]]:
    """``move()`` on a thread of its own, once ``robot``'s base moves: the thread, and the list
    that holds the ``error`` the move raised once it has raised one."""
    raised: list[BaseException] = []

    def run() -> None:
        try:
            move()
        except error as exc:
            raised.append(exc)

    worker = threading.Thread(target=run, daemon=True)
    worker.start()
    wait_for(lambda: robot.motion.moveIsActive())
    return worker, raised


class SimulatedRobot:
    """A ``demoshape robot simulate`` process (``--stepped-clock``, or a real clock ``speed``
    times faster than real time; the right arm at ``arm_stiffness``) and a qi session to it."""

    def __init__(
        self,
        listen: str = "tcp://127.0.0.1:0",
        start_pose: str = "0,0,0",
        speed: float | None = None,
        arm_stiffness: float = 1.0,
    ) -> None:
        code = "from demoshape.cli import main; main()"
        clock = ["--stepped-clock"] if speed is None else ["--speed", str(speed)]
        arguments = ["robot", "simulate", "--listen", listen, *clock]
        arguments += ["--arm-stiffness", str(arm_stiffness)]
        self.process = subprocess.Popen(
            [sys.executable, "-c", code, *arguments, "--start-pose", start_pose, "--json"],
            stdout=subprocess.PIPE,
            stderr=subprocess.DEVNULL,
            text=True,
        )
        self.announcement = self._read_announcement()
        self.url: str = self.announcement["listening"]
        self.session = new_session()
        self.session.connect(self.url)
        self.test: Any = self.session.service("DemoshapeSimulation")
        self.motion: Any = self.session.service("ALMotion")

    def _read_announcement(self) -> dict[str, Any]:
        """The JSON the command prints once it listens (stdout holds nothing else)."""
        found: dict[str, Any] = {}

        def read() -> None:
            assert self.process.stdout is not None
            text = ""
            for line in self.process.stdout:
                text += line
                if line.startswith("}"):
                    found.update(json.loads(text))
                    return

        reader = threading.Thread(target=read, daemon=True)
        reader.start()
        reader.join(START_TIMEOUT_S)
        if not found:
            self.process.kill()
            raise RuntimeError("the simulated robot did not start")
        return found

    def run_while_advancing(self, work: Callable[[], Any], step_s: float = 0.5) -> Any:
        """Run a blocking adapter call on a thread, advancing simulated time until it returns."""
        outcome: dict[str, Any] = {}

        def run() -> None:
            try:
                outcome["value"] = work()
            except Exception as exc:
                outcome["error"] = exc

        worker = threading.Thread(target=run, daemon=True)
        worker.start()
        deadline = time.monotonic() + 20
        while worker.is_alive() and time.monotonic() < deadline:
            self.test.advance(step_s)
            worker.join(0.01)
        assert not worker.is_alive(), "the call did not return"
        if "error" in outcome:
            raise outcome["error"]
        return outcome.get("value")

    def kill(self) -> None:
        """SIGKILL the robot (a lost connection, as a cable pulled)."""
        self.process.kill()
        self.process.wait(timeout=10)

    def close(self) -> None:
        """Close the session and stop the process."""
        self.session.close()
        if self.process.poll() is None:
            self.process.terminate()
            self.process.wait(timeout=10)
        if self.process.stdout is not None:
            self.process.stdout.close()


class StepPacer:
    """A recording pacer that takes one sample per :meth:`step`, stamped ``k * period_s``."""

    def __init__(self, period_s: float) -> None:
        self._period = period_s
        self._ticks = 0
        self._waiting = False
        self._permits = 0
        self._changed = threading.Condition()

    def now(self) -> float:
        """Ticks so far times the period."""
        return self._ticks * self._period

    def pause(self, stop: threading.Event, seconds: float) -> bool:
        """Wait for :meth:`step` (False) or for ``stop`` (True)."""
        with self._changed:
            self._waiting = True
            self._changed.notify_all()
            while self._permits == 0:
                if stop.is_set():
                    return True
                self._changed.wait(0.01)
            self._permits -= 1
            self._waiting = False
            return False

    def step(self) -> None:
        """Let the recorder take one sample and wait until it has."""
        with self._changed:
            assert self._changed.wait_for(lambda: self._waiting, 10)
            self._permits += 1
            self._changed.notify_all()
            assert self._changed.wait_for(lambda: self._permits == 0 and self._waiting, 10)
            self._ticks += 1
