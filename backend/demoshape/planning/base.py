"""The planner interface: counts collected so far -> the interval to ask for next."""

from __future__ import annotations

from typing import Protocol, runtime_checkable

import numpy as np
from numpy.typing import NDArray


@runtime_checkable
class Planner(Protocol):
    """Chooses the next target interval a_t (eq. 2) from the state s_t = D_t (eq. 1).

    ``next_interval`` returns a 0-based interval index, or ``None`` when the planner gives no
    guidance (natural collection: the teacher throws where they like).
    """

    @property
    def name(self) -> str:
        """Short name, e.g. ``exact`` or ``ppo``."""
        ...

    @property
    def checksum(self) -> str:
        """Identity of the planner's parameters (a policy or model file's sha256)."""
        ...

    def next_interval(self, counts: NDArray[np.int64]) -> int | None:
        """The interval to ask for after the demonstrations counted in ``counts``."""
        ...
