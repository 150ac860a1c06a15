"""Pepper in a pybullet client: load the primitive URDF, pose the arm, move the base along x."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pybullet
from numpy.typing import ArrayLike, NDArray

from demoshape.core.trajectory import TRAJECTORY_JOINTS
from demoshape.sim.kinematics import (
    BASE_JOINT,
    HAND_LINK,
    RECORDED_POSTURE,
    LegPosture,
)
from demoshape.sim.urdf import urdf_path


@dataclass(frozen=True)
class PepperModel:
    """A loaded Pepper: its body id in ``client`` and joint and link indices by name."""

    client: int
    body: int
    joints: dict[str, int]
    links: dict[str, int]

    def set_base_x(self, x: float) -> None:
        """Place the robot's standing position at world x (m)."""
        pybullet.resetJointState(self.body, self.joints[BASE_JOINT], x, physicsClientId=self.client)

    def set_posture(self, posture: LegPosture) -> None:
        """Set the leg joints (KneePitch, HipPitch; HipRoll 0)."""
        for name, value in (
            ("KneePitch", posture.knee_pitch),
            ("HipPitch", posture.hip_pitch),
            ("HipRoll", 0.0),
        ):
            pybullet.resetJointState(
                self.body, self.joints[name], value, physicsClientId=self.client
            )

    def set_arm(self, values: ArrayLike) -> None:
        """Set the right arm to 5 joint values (+ RHand) in the paper's column order."""
        q = np.asarray(values, dtype=np.float64)
        if q.shape not in ((5,), (6,)):
            raise ValueError("an arm pose is 5 joint values (+ RHand)")
        for name, value in zip(TRAJECTORY_JOINTS, q, strict=False):
            pybullet.resetJointState(
                self.body, self.joints[name], float(value), physicsClientId=self.client
            )

    def link_position(self, link: str = HAND_LINK) -> NDArray[np.float64]:
        """World position of a link's frame (the URDF frame, not its centre of mass)."""
        state = pybullet.getLinkState(
            self.body, self.links[link], computeForwardKinematics=True, physicsClientId=self.client
        )
        return np.array(state[4], dtype=np.float64)


def load_pepper(
    client: int, base_x: float = 0.0, posture: LegPosture = RECORDED_POSTURE
) -> PepperModel:
    """Load the primitive Pepper into ``client`` (fixed root, base at ``base_x``)."""
    body = pybullet.loadURDF(str(urdf_path()), useFixedBase=True, physicsClientId=client)
    joints: dict[str, int] = {}
    links: dict[str, int] = {}
    for i in range(pybullet.getNumJoints(body, physicsClientId=client)):
        info = pybullet.getJointInfo(body, i, physicsClientId=client)
        joints[info[1].decode()] = i
        links[info[12].decode()] = i
    model = PepperModel(client=client, body=body, joints=joints, links=links)
    model.set_posture(posture)
    model.set_base_x(base_x)
    return model
