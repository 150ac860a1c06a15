"""Forward kinematics of Pepper's right hand in numpy (independent of pybullet).

The chain and its numbers come from the packaged URDF (:mod:`demoshape.sim.urdf`). Positions
are in NAOqi's FRAME_ROBOT (``base_link``: on the floor under the robot, x forward, z up),
the frame of the paper's recorded hand trajectories (§IV-B). The hand point is the URDF's
``r_gripper`` frame, NAOqi's RHand point.

The leg joints (KneePitch, HipPitch) tilt the torso. :data:`RECORDED_POSTURE` is the posture
that best explains the paper's recorded hand positions from its recorded joint values
(:func:`demoshape.sim.calibration.fit_leg_posture` over the 408 forward throws): with it the
median hand error is 7 mm, with straight legs 29 mm.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cache

import numpy as np
from numpy.typing import ArrayLike, NDArray

from demoshape.core.trajectory import ARM_JOINTS, HAND_JOINT
from demoshape.sim.urdf import JointSpec, chain_to, joint_specs

HAND_LINK = "r_gripper"
BASE_JOINT = "base_x"


@dataclass(frozen=True)
class LegPosture:
    """Angles (rad) of the leg joints; HipRoll stays 0 in every posture used here."""

    knee_pitch: float = 0.0
    hip_pitch: float = 0.0


RECORDED_POSTURE = LegPosture(knee_pitch=0.0260, hip_pitch=-0.0871)
"""Leg posture fitted to the paper's recordings (see the module docstring)."""


def _rpy_matrix(rpy: NDArray[np.float64]) -> NDArray[np.float64]:
    roll, pitch, yaw = rpy
    cr, sr = np.cos(roll), np.sin(roll)
    cp, sp = np.cos(pitch), np.sin(pitch)
    cy, sy = np.cos(yaw), np.sin(yaw)
    rx = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
    ry = np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
    rz = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
    return np.asarray(rz @ ry @ rx, dtype=np.float64)


def _axis_rotations(axis: NDArray[np.float64], angles: NDArray[np.float64]) -> NDArray[np.float64]:
    """Rodrigues rotation matrices about a unit ``axis``, one per angle: shape (n, 3, 3)."""
    k = axis / np.linalg.norm(axis)
    cross = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    s = np.sin(angles)[:, None, None]
    c = np.cos(angles)[:, None, None]
    return np.asarray(np.eye(3) + s * cross + (1 - c) * (cross @ cross), dtype=np.float64)


@cache
def _hand_chain() -> tuple[JointSpec, ...]:
    return chain_to(HAND_LINK)


def hand_poses(
    arm: ArrayLike, posture: LegPosture = RECORDED_POSTURE, base_x: float = 0.0
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Positions (n, 3) and rotation matrices (n, 3, 3) of the right hand for n arm poses.

    ``arm`` holds the five arm joints of :data:`ARM_JOINTS`; a sixth column (RHand) is
    accepted and ignored: the opening moves neither NAOqi's hand point nor its frame (the
    URDF's RHand joint turns only the gripper shape). Frame: the world, which is FRAME_ROBOT
    when ``base_x`` is 0.
    """
    q = np.atleast_2d(np.asarray(arm, dtype=np.float64))
    if q.ndim != 2 or q.shape[1] not in (5, 6):
        raise ValueError("arm poses must have 5 or 6 columns")
    n = len(q)
    values = {
        **dict(zip(ARM_JOINTS, q.T[:5], strict=True)),
        HAND_JOINT: np.zeros(n),
        BASE_JOINT: np.full(n, base_x),
        "KneePitch": np.full(n, posture.knee_pitch),
        "HipPitch": np.full(n, posture.hip_pitch),
        "HipRoll": np.zeros(n),
    }
    rotation = np.broadcast_to(np.eye(3), (n, 3, 3)).copy()
    position = np.zeros((n, 3))
    for spec in _hand_chain():
        position = position + rotation @ spec.xyz
        rotation = rotation @ _rpy_matrix(spec.rpy)
        if spec.kind == "revolute":
            rotation = rotation @ _axis_rotations(spec.axis, values[spec.name])
        elif spec.kind == "prismatic":
            position = position + (rotation @ spec.axis) * values[spec.name][:, None]
    return position, rotation


def rotation_to_naoqi_angles(rotation: ArrayLike) -> NDArray[np.float64]:
    """NAOqi's Position6D angles (wx, wy, wz) of rotation matrices, R = Rz(wz) Ry(wy) Rx(wx)."""
    r = np.asarray(rotation, dtype=np.float64)
    wx = np.arctan2(r[..., 2, 1], r[..., 2, 2])
    wy = np.arcsin(np.clip(-r[..., 2, 0], -1.0, 1.0))
    wz = np.arctan2(r[..., 1, 0], r[..., 0, 0])
    return np.stack([wx, wy, wz], axis=-1)


def hand_trajectory(
    arm: ArrayLike, posture: LegPosture = RECORDED_POSTURE, base_x: float = 0.0
) -> NDArray[np.float64]:
    """Hand poses (n, 6) as in the paper's ``robot_hand_trajs`` files: x, y, z, wx, wy, wz."""
    position, rotation = hand_poses(arm, posture, base_x)
    return np.concatenate([position, rotation_to_naoqi_angles(rotation)], axis=1)


def hand_positions(
    arm: ArrayLike, posture: LegPosture = RECORDED_POSTURE, base_x: float = 0.0
) -> NDArray[np.float64]:
    """Right-hand positions (n, 3) for n arm poses; see :func:`hand_poses`."""
    return hand_poses(arm, posture, base_x)[0]


def within_limits(arm: ArrayLike) -> NDArray[np.float64]:
    """Arm joint values (..., 5) clamped to the URDF's limits, as the robot clamps commands.

    A BC policy rolled out closed loop can ask for any value (tens of radians once it has
    left the demonstrations' states); the arm stops at its limits.
    """
    specs = joint_specs()
    q = np.asarray(arm, dtype=np.float64)[..., : len(ARM_JOINTS)]
    low = np.array([specs[n].lower for n in ARM_JOINTS])
    high = np.array([specs[n].upper for n in ARM_JOINTS])
    return np.asarray(np.clip(q, low, high), dtype=np.float64)
