"""The planner interface: counts collected so far -> the interval to ask for next."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, Protocol, cast, runtime_checkable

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


@dataclass(frozen=True)
class Observation:
    """One demonstration as a planner saw it: where it asked to aim, where it landed.

    Both are positions along the binned axis in interval units (0 at the lower edge of the
    valid range, N at the upper edge).
    """

    aim: float
    position: float


@dataclass(frozen=True)
class PlannerDecision:
    """Where the robot asks the teacher to aim and the interval it hopes for.

    ``belief`` and ``expected_deviation`` are what a model-learning planner believed when it
    decided (JSON-ready), for the record.
    """

    aim: float
    interval: int
    belief: dict[str, Any] | None = None
    expected_deviation: float | None = None


@runtime_checkable
class AimingPlanner(Planner, Protocol):
    """A planner that may aim anywhere and may learn from the teacher's history."""

    def decide(self, counts: NDArray[np.int64], history: Sequence[Observation]) -> PlannerDecision:
        """The decision after the demonstrations counted in ``counts`` and seen in ``history``."""
        ...


# Whether a planner class is an AimingPlanner: isinstance against a runtime-checkable Protocol
# looks up every member at each call (tens of µs on the request path); classes do not change.
_AIMING: dict[type, bool] = {}


def decide(
    planner: Planner, counts: NDArray[np.int64], history: Sequence[Observation]
) -> PlannerDecision | None:
    """Ask any planner for a decision: the paper's planners aim at the interval's centre."""
    aiming = _AIMING.get(type(planner))
    if aiming is None:
        aiming = _AIMING[type(planner)] = isinstance(planner, AimingPlanner)
    if aiming:
        return cast(AimingPlanner, planner).decide(counts, history)
    interval = planner.next_interval(counts)
    return None if interval is None else PlannerDecision(aim=interval + 0.5, interval=interval)
