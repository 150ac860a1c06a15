"""The paper's recorded throw: 30 samples of the right arm's six values, in its column order.

One definition for every layer: the domain checks a stored trajectory's shape, the paper's
files are parsed, the simulator and the robot name the joints, the learner takes the first five
as its action (paper §IV-B.1: episode length L = 30, joint trajectories of the RArm chain).
The price is that the method's package knows NAOqi's joint names.
"""

from __future__ import annotations

ARM_JOINTS = ("RShoulderPitch", "RShoulderRoll", "RElbowYaw", "RElbowRoll", "RWristYaw")
"""The five right-arm joints of the BC action (paper §IV-B.1), in the paper's column order."""
HAND_JOINT = "RHand"
"""Hand opening 0..1, the sixth column of the paper's joint trajectories."""
TRAJECTORY_JOINTS = (*ARM_JOINTS, HAND_JOINT)
"""The six columns of a recorded or played throw (the RArm chain of NAOqi)."""
TRAJECTORY_SAMPLES = 30
"""Samples of a recorded or played throw (paper §IV-B.1)."""
TRAJECTORY_SHAPE = (TRAJECTORY_SAMPLES, len(TRAJECTORY_JOINTS))
"""A stored throw's trajectory: samples x values (joints, or the hand's pose)."""
