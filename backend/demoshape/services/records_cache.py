"""A per-process cache of participants' session records, validated by their lock version, bounded.

The design and its trade-offs: ``docs/design/services-records_cache.md``.
"""

from __future__ import annotations

import threading
import time
from collections import OrderedDict
from collections.abc import Callable
from dataclasses import dataclass

from demoshape.store.models import Demonstration, Participant, SessionEvent
from demoshape.study.snapshot import SessionSnapshot

MAX_ROWS = 20_000
IDLE_S = 120.0


@dataclass
class SessionRecords:
    """A participant's row, demonstrations and events (in order), and whether they answered.

    ``snapshot`` is the session derived from exactly these records, when it is timeless.
    """

    participant: Participant
    demonstrations: list[Demonstration]
    events: list[SessionEvent]
    answered: bool
    snapshot: SessionSnapshot | None = None

    def copy(self) -> SessionRecords:
        """A copy whose lists can be appended to without touching this one."""
        return SessionRecords(
            self.participant,
            list(self.demonstrations),
            list(self.events),
            self.answered,
            self.snapshot,
        )

    @property
    def rows(self) -> int:
        """The rows these records hold: the participant's, their demonstrations and events."""
        return 1 + len(self.demonstrations) + len(self.events)


@dataclass
class _Entry:
    version: int
    records: SessionRecords
    touched: float


class RecordsCache:
    """Records by participant id, each tagged with the lock version they were read at; the
    least recently used first. ``clock`` gives seconds that never go back (monotonic)."""

    def __init__(
        self,
        max_rows: int = MAX_ROWS,
        idle_s: float = IDLE_S,
        clock: Callable[[], float] = time.monotonic,
    ) -> None:
        self.max_rows = max_rows
        self.idle_s = idle_s
        self._clock = clock
        self._entries: OrderedDict[int, _Entry] = OrderedDict()
        self._rows = 0
        self._lock = threading.Lock()

    def get(self, participant_id: int, lock_version: int) -> SessionRecords | None:
        """A copy of the cached records, if they are of ``lock_version``."""
        with self._lock:
            now = self._clock()
            self._drop_idle(now)
            entry = self._entries.get(participant_id)
            if entry is None or entry.version != lock_version:
                if entry is not None and entry.version < lock_version:
                    self._drop(participant_id)  # stale for good: versions only advance
                return None
            entry.touched = now
            self._entries.move_to_end(participant_id)
            return entry.records.copy()

    def put(self, participant_id: int, lock_version: int, records: SessionRecords) -> None:
        """Remember ``records`` as of ``lock_version`` (a newer version wins over an older)."""
        with self._lock:
            now = self._clock()
            entry = self._entries.get(participant_id)
            if entry is not None and entry.version > lock_version:
                return
            self._drop(participant_id)
            kept = records.copy()
            self._entries[participant_id] = _Entry(lock_version, kept, now)
            self._rows += kept.rows
            self._drop_idle(now)
            while self._rows > self.max_rows and self._entries:
                self._drop(next(iter(self._entries)))

    def forget(self, participant_id: int) -> None:
        """Drop the participant's records (an erased participant's)."""
        with self._lock:
            self._drop(participant_id)

    @property
    def rows(self) -> int:
        """The rows the cached records hold now (at most ``max_rows``)."""
        return self._rows

    def __len__(self) -> int:
        return len(self._entries)

    def _drop_idle(self, now: float) -> None:
        while self._entries:
            oldest, entry = next(iter(self._entries.items()))
            if now - entry.touched < self.idle_s:
                return
            self._drop(oldest)

    def _drop(self, participant_id: int) -> None:
        entry = self._entries.pop(participant_id, None)
        if entry is not None:
            self._rows -= entry.records.rows
