"""Calibration of the simulation against the paper's recordings (§IV-B), one task at a time.

Two things are not recorded. The leg posture of the robot during the recordings is fitted to
the recorded hand positions (:func:`fit_leg_posture`). The release model's three numbers (time
base, push speed, launch elevation; :mod:`.release`) are fitted to the measured landing
distances of a task's throws (:func:`fit_release`), with the closed-form flight.

The fit minimises the mean absolute error between replayed and measured landings **plus** the
1-Wasserstein distance between their distributions. The error alone is not enough: the 30
samples of a recording determine its landing only in part, so the fit that minimises the error
shrinks every landing toward the mean (a constant push, a slow time base) and the simulated
throws would then span too little of the landing area to teach or test anything. The
Wasserstein term holds the simulated landings' spread to the measured one. The price: the fit
accepts a slightly larger error (forward about 0.01 m) than the error-only optimum.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.optimize import least_squares, minimize

from demoshape.sim.ballistics import BALL_RADIUS_M, GRAVITY_M_S2
from demoshape.sim.kinematics import LegPosture, hand_positions
from demoshape.sim.release import ReleaseModel, ReleaseRule, checked_path, releasing_interval

PERIOD_BOUNDS_S = (0.02, 0.3)
"""30 samples over 0.6 s to 9 s: the range of plausible time bases of a recorded throw."""
PUSH_BOUNDS_M_S = (0.0, 3.0)
ELEVATION_BOUNDS_RAD = (0.0, math.radians(60.0))


@dataclass(frozen=True, eq=False)
class ReleasePoints:
    """Per hand path: where the releasing interval ends and the hand's step along the throw."""

    positions: NDArray[np.float64]
    steps_m: NDArray[np.float64]
    direction: int


def release_points(
    hand_paths: Sequence[ArrayLike],
    direction: int,
    rule: ReleaseRule = ReleaseRule.PEAK_TASK_SPEED,
) -> ReleasePoints:
    """The releasing interval of each path; it does not depend on the fitted numbers."""
    probe = ReleaseModel(period_s=1.0, direction=direction, rule=rule)
    positions, steps = [], []
    for hand_path in hand_paths:
        path = checked_path(hand_path)
        interval, step = releasing_interval(path, probe)
        positions.append(path[interval + 1])
        steps.append(step)
    return ReleasePoints(np.array(positions), np.array(steps), direction)


def closed_form_distances(
    points: ReleasePoints, period_s: float, push_speed_m_s: float, elevation_rad: float
) -> NDArray[np.float64]:
    """Landing distances (m, along the throw, robot at x = 0) of drag-free flights."""
    speed = points.steps_m / period_s + push_speed_m_s
    up = speed * math.sin(elevation_rad)
    height = points.positions[:, 2] - BALL_RADIUS_M
    time = (up + np.sqrt(up**2 + 2 * GRAVITY_M_S2 * height)) / GRAVITY_M_S2
    start = points.direction * points.positions[:, 0]
    return np.asarray(start + speed * math.cos(elevation_rad) * time, dtype=np.float64)


def calibration_loss(simulated: ArrayLike, measured: ArrayLike) -> float:
    """Mean absolute error plus the 1-Wasserstein distance of the two samples (m)."""
    s = np.asarray(simulated, dtype=np.float64)
    m = np.asarray(measured, dtype=np.float64)
    return float(np.mean(np.abs(s - m)) + np.mean(np.abs(np.sort(s) - np.sort(m))))


def _grid(points: ReleasePoints, measured: NDArray[np.float64]) -> NDArray[np.float64]:
    best, best_loss = np.zeros(3), math.inf
    for period in np.geomspace(*PERIOD_BOUNDS_S, 24):
        for push in np.linspace(*PUSH_BOUNDS_M_S, 31):
            for elevation in np.linspace(*ELEVATION_BOUNDS_RAD, 13):
                loss = calibration_loss(
                    closed_form_distances(points, period, push, elevation), measured
                )
                if loss < best_loss:
                    best, best_loss = np.array([period, push, elevation]), loss
    return best


def fit_release(
    hand_paths: Sequence[ArrayLike],
    landing_distances_m: ArrayLike,
    direction: int,
    rule: ReleaseRule = ReleaseRule.PEAK_TASK_SPEED,
) -> ReleaseModel:
    """The release model that best replays a task's throws (module docstring): a grid, then
    a bounded Nelder-Mead refinement of the three numbers."""
    measured = np.asarray(landing_distances_m, dtype=np.float64)
    if len(hand_paths) != len(measured) or len(measured) < 2:
        raise ValueError("one measured landing per hand path, at least two")
    points = release_points(hand_paths, direction, rule)

    def loss(x: NDArray[np.float64]) -> float:
        return calibration_loss(closed_form_distances(points, *x), measured)

    bounds = [PERIOD_BOUNDS_S, PUSH_BOUNDS_M_S, ELEVATION_BOUNDS_RAD]
    refined = minimize(loss, _grid(points, measured), method="Nelder-Mead", bounds=bounds)
    period, push, elevation = (float(v) for v in refined.x)
    return ReleaseModel(period, push, elevation, direction, rule)


@dataclass(frozen=True)
class PostureFit:
    """A fitted leg posture and the hand position errors (m) it leaves."""

    posture: LegPosture
    median_error_m: float
    p95_error_m: float
    n_samples: int


def fit_leg_posture(
    joint_trajectories: Sequence[ArrayLike], hand_trajectories: Sequence[ArrayLike]
) -> PostureFit:
    """Fit KneePitch and HipPitch so that the FK of the joints meets the recorded hands.

    Robust least squares (soft L1 with a 1 cm scale): a few samples pair a joint reading and
    a hand reading taken at different instants of a fast move.
    """
    if len(joint_trajectories) != len(hand_trajectories) or not joint_trajectories:
        raise ValueError("one hand trajectory per joint trajectory, at least one")
    joints = np.concatenate([np.asarray(q, dtype=np.float64) for q in joint_trajectories])
    hands = np.concatenate([np.asarray(h, dtype=np.float64)[:, :3] for h in hand_trajectories])
    if joints.shape[0] != hands.shape[0]:
        raise ValueError("joint and hand trajectories must have the same samples")

    def residuals(x: NDArray[np.float64]) -> NDArray[np.float64]:
        error = hand_positions(joints, LegPosture(float(x[0]), float(x[1]))) - hands
        return np.asarray(error.ravel(), dtype=np.float64)

    fit = least_squares(residuals, np.zeros(2), loss="soft_l1", f_scale=0.01)
    posture = LegPosture(float(fit.x[0]), float(fit.x[1]))
    errors = np.linalg.norm(hand_positions(joints, posture) - hands, axis=1)
    return PostureFit(
        posture=posture,
        median_error_m=float(np.median(errors)),
        p95_error_m=float(np.percentile(errors, 95)),
        n_samples=len(errors),
    )
