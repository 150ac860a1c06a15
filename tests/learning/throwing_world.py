"""A synthetic throwing world: a two-link arm's forward kinematics and a landing rule."""

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

START = np.array([-1.0, -0.1, 1.5, 1.4, -1.5])
SWING = np.array([2.0, 0.1, 0.0, -0.8, 0.2])


def fk(q: NDArray[np.float64]) -> tuple[float, float, float]:
    """Hand position of a planar two-link arm (shoulder pitch, elbow roll) with a roll offset."""
    x = 0.1 + 0.2 * np.cos(q[0]) + 0.15 * np.cos(q[0] + q[3])
    y = -0.15 + 0.05 * np.sin(q[1])
    z = 0.9 + 0.2 * np.sin(q[0]) + 0.15 * np.sin(q[0] + q[3])
    return float(x), float(y), float(z)


def land(trajectory: NDArray[np.float64]) -> float:
    """Landing distance grows with the shoulder's swing: 0.3 m (none) to 1.5 m (full)."""
    assert trajectory.shape == (30, 5)
    return 0.3 + 0.6 * float(trajectory[-1, 0] - trajectory[0, 0])


@dataclass(frozen=True)
class Demo:
    landing_distance: float
    joints: NDArray[np.float64]
    hand: NDArray[np.float64]


def demo(strength: float) -> Demo:
    """A swing of the given strength in [0, 1], with its hand trajectory and landing."""
    ramp = (np.arange(30) / 29.0)[:, None]
    arm = START + ramp * strength * SWING
    joints = np.hstack([arm, np.zeros((30, 1))])
    hand = np.hstack([np.array([fk(q) for q in arm]), np.zeros((30, 3))])
    return Demo(land(arm), joints, hand)


def demos(strengths: NDArray[np.float64]) -> list[Demo]:
    return [demo(float(s)) for s in strengths]
