"""When and how the ball leaves Pepper's hand, from a sampled hand path (§IV-B.1).

The design and its trade-offs: ``docs/design/sim-release.md``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import StrEnum

import numpy as np
from numpy.typing import ArrayLike, NDArray


class ReleaseRule(StrEnum):
    """Which sampled interval releases the ball."""

    PEAK_TASK_SPEED = "peak-task-speed"
    LAST_SAMPLE = "last-sample"


@dataclass(frozen=True)
class ReleaseModel:
    """The named numbers of a release (see the module docstring); defaults: no push, level."""

    period_s: float
    push_speed_m_s: float = 0.0
    elevation_rad: float = 0.0
    direction: int = 1
    rule: ReleaseRule = ReleaseRule.PEAK_TASK_SPEED

    def __post_init__(self) -> None:
        if not (math.isfinite(self.period_s) and self.period_s > 0):
            raise ValueError("the sample period must be positive")
        if not (math.isfinite(self.push_speed_m_s) and self.push_speed_m_s >= 0):
            raise ValueError("the push speed must not be negative")
        if not (math.isfinite(self.elevation_rad) and abs(self.elevation_rad) < math.pi / 2):
            raise ValueError("the launch elevation must lie within (-90, 90) degrees")
        if self.direction not in (1, -1):
            raise ValueError("the task direction is +1 (forward) or -1 (backward)")
        object.__setattr__(self, "rule", ReleaseRule(self.rule))

    def launch_velocity(self, speed_m_s: float) -> NDArray[np.float64]:
        """The ball's velocity (world frame) for a release speed, along the task's direction."""
        horizontal = speed_m_s * math.cos(self.elevation_rad)
        return np.array(
            [self.direction * horizontal, 0.0, speed_m_s * math.sin(self.elevation_rad)]
        )


@dataclass(frozen=True)
class Release:
    """The ball's state as it leaves the hand: sample index, time, position and velocity."""

    index: int
    time_s: float
    position: NDArray[np.float64]
    velocity: NDArray[np.float64]


def checked_path(hand_path: ArrayLike) -> NDArray[np.float64]:
    """A hand path as n >= 2 finite samples of x, y, z (extra columns dropped)."""
    path = np.asarray(hand_path, dtype=np.float64)
    if path.ndim != 2 or path.shape[0] < 2 or path.shape[1] < 3:
        raise ValueError("a hand path needs at least two samples of x, y, z")
    if not np.all(np.isfinite(path[:, :3])):
        raise ValueError("a hand path must be finite")
    return path[:, :3]


def releasing_interval(path: NDArray[np.float64], model: ReleaseModel) -> tuple[int, float]:
    """The releasing interval's index and the hand's step along the throw in it (m, >= 0)."""
    along = model.direction * np.diff(path[:, 0])
    if model.rule is ReleaseRule.PEAK_TASK_SPEED:
        interval = int(np.argmax(along))
    else:
        interval = len(along) - 1
    return interval, max(float(along[interval]), 0.0)


def release_from_hand_path(hand_path: ArrayLike, model: ReleaseModel) -> Release:
    """The release from a hand path sampled every ``model.period_s`` (module docstring)."""
    path = checked_path(hand_path)
    interval, step = releasing_interval(path, model)
    end = interval + 1
    speed = step / model.period_s + model.push_speed_m_s
    return Release(
        index=end,
        time_s=end * model.period_s,
        position=path[end].copy(),
        velocity=model.launch_velocity(speed),
    )
