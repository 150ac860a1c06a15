"""A per-process cache of participants' session records, validated by their lock version.

Every write to a session advances the participant's lock version in the same transaction, so
records cached at version v are exactly what the database holds while the row still says v,
whichever process wrote last. A request then reads one row instead of the whole session, and
a submission only the row's lock version. With them the cache keeps the session derived from
them when that does not depend on the time, so a request at the same version derives nothing.
Cached objects are never modified: a write appends to a copy of the lists and replaces the
participant by a copy at its new lock version.

With several server processes (``serve --workers``) each keeps its own cache, validated the
same way, so a write in one is seen by the next read in any other; nothing is broadcast. The
price: every request reads the participant's row, and a process whose entry another process
made stale reads the whole session again on its next request there (a station's requests land
on whichever worker accepted its connection).
"""

from __future__ import annotations

import threading
from dataclasses import dataclass

from demoshape.store.models import Demonstration, Participant, SessionEvent
from demoshape.study.snapshot import SessionSnapshot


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


class RecordsCache:
    """Records by participant id, each tagged with the lock version they were read at."""

    def __init__(self) -> None:
        self._entries: dict[int, tuple[int, SessionRecords]] = {}
        self._lock = threading.Lock()

    def get(self, participant_id: int, lock_version: int) -> SessionRecords | None:
        """A copy of the cached records, if they are of ``lock_version``."""
        with self._lock:
            entry = self._entries.get(participant_id)
        if entry is None or entry[0] != lock_version:
            return None
        return entry[1].copy()

    def put(self, participant_id: int, lock_version: int, records: SessionRecords) -> None:
        """Remember ``records`` as of ``lock_version`` (a newer version wins over an older)."""
        with self._lock:
            entry = self._entries.get(participant_id)
            if entry is None or entry[0] <= lock_version:
                self._entries[participant_id] = (lock_version, records.copy())

    def forget(self, participant_id: int) -> None:
        """Drop the participant's records (an erased participant's)."""
        with self._lock:
            self._entries.pop(participant_id, None)
