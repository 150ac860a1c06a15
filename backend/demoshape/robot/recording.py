"""Sampling a kinesthetic demonstration on a thread of its own, paced by an injectable pacer.

The sampler takes one sample per period (at least one), timestamped by the pacer, and the
caller resamples the whole bracket (start to stop) to the paper's 30 samples. It does not look
for the throw inside the bracket: what the teacher does between record and stop is the
demonstration, so a late stop stretches the still end over more of the 30 samples.
"""

from __future__ import annotations

import threading
import time
from collections.abc import Callable
from typing import Protocol

import numpy as np
from numpy.typing import NDArray

Sample = tuple[list[float], list[float]]
"""One sample: the six joint values and the hand's pose."""


class Pacer(Protocol):
    """When samples are taken: the time stamps and the wait between two samples."""

    def now(self) -> float:
        """Seconds, for the samples' time stamps."""
        ...

    def pause(self, stop: threading.Event, seconds: float) -> bool:
        """Wait ``seconds`` (or until the next tick); True when ``stop`` was set."""
        ...


class RealPacer:
    """Wall-clock pacing: monotonic time stamps, waits on the stop event."""

    def now(self) -> float:
        """Monotonic seconds."""
        return time.monotonic()

    def pause(self, stop: threading.Event, seconds: float) -> bool:
        """Wait up to ``seconds`` for ``stop``."""
        return stop.wait(seconds)


class Recorder:
    """Samples ``sample()`` every ``period_s`` from :meth:`start` until :meth:`stop`."""

    def __init__(self, sample: Callable[[], Sample], period_s: float, pacer: Pacer) -> None:
        self._sample = sample
        self._period = period_s
        self._pacer = pacer
        self._stop = threading.Event()
        self._times: list[float] = []
        self._rows: list[list[float]] = []
        self._error: Exception | None = None
        self._thread = threading.Thread(target=self._run, name="robot-recording", daemon=True)

    @property
    def samples(self) -> int:
        """Samples taken so far."""
        return len(self._times)

    def start(self) -> None:
        """Start sampling."""
        self._thread.start()

    def _run(self) -> None:
        started = self._pacer.now()
        wait = 0.0
        while not self._pacer.pause(self._stop, wait):
            if not self._take():
                return
            wait = max(0.0, started + len(self._times) * self._period - self._pacer.now())

    def _take(self) -> bool:
        try:
            joints, hand = self._sample()
        except Exception as exc:  # reported by stop(), which the caller always reaches
            self._error = exc
            return False
        self._rows.append([*joints, *hand])
        self._times.append(self._pacer.now())
        return True

    def stop(self) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Stop; the time stamps (n,) and rows (n, 12). Re-raises a failed sample's error."""
        self._stop.set()
        self._thread.join()
        if self._error is None and not self._times:
            self._take()
        if self._error is not None:
            raise self._error
        return np.asarray(self._times, dtype=np.float64), np.asarray(self._rows, dtype=np.float64)
