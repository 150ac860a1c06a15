"""Domain errors; the web layer maps each to an HTTP problem."""

from __future__ import annotations

from demoshape.study.planner_state import PlannerStatus


class StudyError(Exception):
    """Base of the study domain's errors."""


class NotFoundError(StudyError):
    """An id that does not exist."""


class StateConflictError(StudyError):
    """A step that the session's (or the study's) state does not allow."""


class StaleVersionError(StudyError):
    """A write made from a version of the session that is no longer the current one."""

    def __init__(self, expected: int, current: int) -> None:
        super().__init__(
            f"the session changed since version {expected} (now {current}): "
            "another station or tab acted on it, or a time limit ended its step; "
            "reload and try again"
        )
        self.expected = expected
        self.current = current


class InvalidInputError(StudyError):
    """Input that is well-formed but wrong for this protocol; ``field`` names the culprit."""

    def __init__(self, field: str, message: str) -> None:
        super().__init__(message)
        self.field = field
        self.message = message


class PlannerUnavailableError(StudyError):
    """The protocol's planner file is missing or does not match the protocol's checksum."""


class PlannerNotReadyError(StateConflictError):
    """The protocol's exact policy is being solved off the request path, or its solve failed:
    an active block waits for it (``status`` says which, and why)."""

    def __init__(self, status: PlannerStatus) -> None:
        if status.state == "solving":
            message = "the active block waits for its planner: the exact policy is being solved"
        else:
            message = f"the active block's planner failed: {status.detail}"
        super().__init__(message)
        self.status = status


class StationUnreachableError(StudyError):
    """The process holding the station's robot did not answer (a worker of a server of
    several processes asks its parent)."""


class PredecessorNotStoredError(StateConflictError):
    """A throw from a station's queue whose predecessor in that queue is not stored: an
    earlier entry was refused, and this one was typed after a write it never saw."""

    def __init__(self, predecessor: str) -> None:
        super().__init__(
            "an earlier entry was refused: the entry queued before this one "
            f"(Idempotency-Key {predecessor}) is not stored, so this one is not stored either"
        )
        self.predecessor = predecessor
