"""What a study's planner is doing: ready, being solved off the request path, or failed.

Only an exact policy too large to solve in a request is ever anything but ``ready``: the study
is stored at once and its active blocks wait (the instruction says so, a throw is refused)
until the policy is on disk, while its familiarisation and natural blocks run as usual.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

PlannerState = Literal["solving", "ready", "failed"]

RETRY_AFTER_S = 5
"""How long a client waits before it asks again about a planner being solved."""


@dataclass(frozen=True)
class PlannerStatus:
    """A planner's state; ``detail`` says why a solve failed (or what is being solved), and
    ``retry_after_s`` when to ask again while it is solving."""

    state: PlannerState
    detail: str | None = None

    @property
    def retry_after_s(self) -> int | None:
        """Seconds to wait before asking again (only while solving)."""
        return RETRY_AFTER_S if self.state == "solving" else None


READY = PlannerStatus("ready")
