"""Calibration of the simulation against the paper's recordings (§IV-B, forward throws).

Two values are not recorded. The leg posture of the robot during the recordings is fitted to
the recorded hand positions (:func:`fit_leg_posture`). The time base of the 30-sample
trajectories (see :mod:`.release`) is chosen to minimise the median absolute error between
the closed-form landing of each replayed throw and its measured landing distance (median,
because some recordings miss the fast part of the throw).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.optimize import least_squares, minimize_scalar
from scipy.stats import spearmanr

from demoshape.sim.ballistics import projectile_landing
from demoshape.sim.kinematics import RECORDED_POSTURE, LegPosture, hand_positions
from demoshape.sim.release import ReleaseRule, release_from_hand_path


@dataclass(frozen=True)
class PeriodFit:
    """A fitted sample period and how well the replayed throws then land."""

    period_s: float
    median_abs_error_m: float
    mean_abs_error_m: float
    median_error_m: float
    spearman: float
    n_throws: int


def replayed_landings(
    hand_paths: Sequence[NDArray[np.float64]], period_s: float, rule: ReleaseRule
) -> NDArray[np.float64]:
    """Closed-form landing distances of hand paths (robot at x = 0) for one sample period."""
    out = np.empty(len(hand_paths))
    for i, path in enumerate(hand_paths):
        release = release_from_hand_path(path, period_s, rule)
        out[i] = projectile_landing(release.position, release.velocity)[0][0]
    return out


def fit_sample_period(
    joint_trajectories: Sequence[ArrayLike],
    landing_distances_m: ArrayLike,
    rule: ReleaseRule = ReleaseRule.PEAK_FORWARD_SPEED,
    posture: LegPosture = RECORDED_POSTURE,
    bounds_s: tuple[float, float] = (0.02, 0.3),
) -> PeriodFit:
    """Fit the sample period to measured landings: a grid, then a bounded refinement."""
    measured = np.asarray(landing_distances_m, dtype=np.float64)
    if len(joint_trajectories) != len(measured) or len(measured) == 0:
        raise ValueError("one measured landing per trajectory, at least one")
    paths = [hand_positions(q, posture) for q in joint_trajectories]

    def loss(period: float) -> float:
        return float(np.median(np.abs(replayed_landings(paths, period, rule) - measured)))

    grid = np.geomspace(*bounds_s, 60)
    best = int(np.argmin([loss(p) for p in grid]))
    lo, hi = grid[max(best - 1, 0)], grid[min(best + 1, len(grid) - 1)]
    period = float(minimize_scalar(loss, bounds=(lo, hi), method="bounded").x)
    error = replayed_landings(paths, period, rule) - measured
    return PeriodFit(
        period_s=period,
        median_abs_error_m=float(np.median(np.abs(error))),
        mean_abs_error_m=float(np.mean(np.abs(error))),
        median_error_m=float(np.median(error)),
        spearman=float(spearmanr(error + measured, measured)[0]),
        n_throws=len(measured),
    )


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
