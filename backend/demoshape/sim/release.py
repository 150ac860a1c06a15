"""When and how the ball leaves Pepper's hand, from a sampled hand path.

The paper's trajectories are 30 samples per throw (§IV-B.1) with no time stamps. Their time
base, :data:`SAMPLE_PERIOD_S`, is calibrated against the measured landing distances of the
paper's 408 forward throws by :func:`demoshape.sim.calibration.fit_sample_period`.

The recorded throws are fast at one moment (often the first samples) and slow at the end: a
release at the last sample would land every recorded throw within 0.3 m of the robot (mean
0.12 m, against a measured 0.94 m). The default rule therefore releases the ball at the end
of the sampled interval where the hand moves forward (+x, towards the landing area) fastest:
the ball rests in the hand and flies on once the hand stops speeding forward. Of the rules
tried on the recordings (fastest interval in any direction, farthest-throwing interval,
fixed launch angle), this one reproduces the measured landings best for its simplicity.
:attr:`ReleaseRule.LAST_SAMPLE` releases at the end of the trajectory instead, for
trajectories made to end at the release.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import StrEnum

import numpy as np
from numpy.typing import ArrayLike, NDArray

SAMPLE_PERIOD_S = 0.0750
"""Time between two of the 30 samples of a throw (s), fitted to the paper's landings."""


class ReleaseRule(StrEnum):
    """Which sampled interval releases the ball (its end point and its mean velocity)."""

    PEAK_FORWARD_SPEED = "peak-forward-speed"
    LAST_SAMPLE = "last-sample"


@dataclass(frozen=True)
class Release:
    """The ball's state as it leaves the hand: sample index, time, position and velocity."""

    index: int
    time_s: float
    position: NDArray[np.float64]
    velocity: NDArray[np.float64]


def release_from_hand_path(
    hand_path: ArrayLike,
    period_s: float = SAMPLE_PERIOD_S,
    rule: ReleaseRule = ReleaseRule.PEAK_FORWARD_SPEED,
) -> Release:
    """The release from a hand path (n >= 2 samples of x, y, z, one every ``period_s``).

    The velocity is the mean over the releasing interval (backward difference); the position
    is the hand at the end of it.
    """
    path = np.asarray(hand_path, dtype=np.float64)
    if path.ndim != 2 or path.shape[0] < 2 or path.shape[1] < 3:
        raise ValueError("a hand path needs at least two samples of x, y, z")
    if not np.all(np.isfinite(path[:, :3])):
        raise ValueError("a hand path must be finite")
    if not period_s > 0:
        raise ValueError("the sample period must be positive")
    steps = np.diff(path[:, :3], axis=0)
    if rule is ReleaseRule.PEAK_FORWARD_SPEED:
        interval = int(np.argmax(steps[:, 0]))
    else:
        interval = len(steps) - 1
    end = interval + 1
    return Release(
        index=end,
        time_s=end * period_s,
        position=path[end, :3].copy(),
        velocity=steps[interval] / period_s,
    )
