"""The primitive URDF: it loads, with Pepper's joints, axes and limits."""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET

import pybullet
import pytest
import yourdfpy

from demoshape.sim.model import load_pepper
from demoshape.sim.urdf import chain_to, joint_specs, urdf_path

# Limits (rad; RHand is the 0..1 opening) from Aldebaran's "Pepper - Joints" documentation,
# written out here independently of the URDF.
EXPECTED_LIMITS = {
    "RShoulderPitch": (-2.0857, 2.0857),
    "RShoulderRoll": (-1.5620, -0.0087),
    "RElbowYaw": (-2.0857, 2.0857),
    "RElbowRoll": (0.0087, 1.5620),
    "RWristYaw": (-1.8239, 1.8239),
    "RHand": (0.0, 1.0),
    "KneePitch": (-0.5149, 0.5149),
    "HipPitch": (-1.0385, 1.0385),
    "HipRoll": (-0.5149, 0.5149),
}
EXPECTED_AXES = {
    "RShoulderPitch": (0, 1, 0),
    "RShoulderRoll": (0, 0, 1),
    "RElbowYaw": (1, 0, 0),
    "RElbowRoll": (0, 0, 1),
    "RWristYaw": (1, 0, 0),
    "base_x": (1, 0, 0),
}


def test_urdf_uses_primitive_shapes_only() -> None:
    root = ET.parse(urdf_path()).getroot()
    shapes = {g.tag for geometry in root.iter("geometry") for g in geometry}
    assert shapes <= {"box", "cylinder", "sphere"}
    assert shapes


def test_pybullet_loads_the_joints_with_their_limits_and_axes() -> None:
    client = pybullet.connect(pybullet.DIRECT)
    try:
        model = load_pepper(client)
        for name, (lower, upper) in EXPECTED_LIMITS.items():
            info = pybullet.getJointInfo(model.body, model.joints[name], physicsClientId=client)
            assert info[2] == pybullet.JOINT_REVOLUTE
            assert info[8] == pytest.approx(lower, abs=1e-4)
            assert info[9] == pytest.approx(upper, abs=1e-4)
        for name, axis in EXPECTED_AXES.items():
            info = pybullet.getJointInfo(model.body, model.joints[name], physicsClientId=client)
            assert info[13] == pytest.approx(axis)
        base = pybullet.getJointInfo(model.body, model.joints["base_x"], physicsClientId=client)
        assert base[2] == pybullet.JOINT_PRISMATIC
    finally:
        pybullet.disconnect(client)


def test_hand_chain_runs_from_the_world_through_the_right_arm() -> None:
    names = [spec.name for spec in chain_to("r_gripper")]
    assert names == [
        "base_x",
        "base_joint",
        "KneePitch",
        "HipPitch",
        "HipRoll",
        "hip_fixed",
        "RShoulderPitch",
        "RShoulderRoll",
        "RElbowYaw",
        "RElbowRoll",
        "RWristYaw",
        "RHand",
    ]


def test_real_dimensions() -> None:
    specs = joint_specs()
    torso_height = sum(
        specs[n].xyz[2] for n in ("base_joint", "KneePitch", "HipPitch", "HipRoll", "hip_fixed")
    )
    assert torso_height == pytest.approx(0.820)
    assert specs["RShoulderPitch"].xyz.tolist() == [-0.057, -0.14974, 0.08682]
    assert specs["RElbowYaw"].xyz[0] == pytest.approx(0.1812)  # upper arm
    assert specs["RWristYaw"].xyz[0] == pytest.approx(0.15)  # forearm
    assert specs["RElbowYaw"].rpy[1] == pytest.approx(-math.radians(9.0), abs=1e-5)


def test_yourdfpy_loads_the_same_joints() -> None:
    robot = yourdfpy.URDF.load(str(urdf_path()), build_scene_graph=True, load_meshes=False)
    for name, (lower, upper) in EXPECTED_LIMITS.items():
        joint = robot.joint_map[name]
        assert joint.limit.lower == pytest.approx(lower, abs=1e-4)
        assert joint.limit.upper == pytest.approx(upper, abs=1e-4)
    assert set(robot.actuated_joint_names) >= set(EXPECTED_LIMITS) | {"base_x"}
