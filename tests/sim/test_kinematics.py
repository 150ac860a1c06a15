"""Numpy forward kinematics of the right hand: known poses, pybullet, the paper's recordings."""

from __future__ import annotations

from collections.abc import Iterator

import numpy as np
import pybullet
import pytest

from demoshape.analysis.paper_data import Demonstration
from demoshape.sim.calibration import fit_leg_posture
from demoshape.sim.kinematics import (
    RECORDED_POSTURE,
    LegPosture,
    hand_poses,
    hand_positions,
    hand_trajectory,
    rotation_to_naoqi_angles,
)
from demoshape.sim.model import PepperModel, load_pepper
from support.shared_data import needs_shared

STRAIGHT = LegPosture()
# Hand-computed from the URDF numbers: torso 0.820 m up, shoulder (-0.057, -0.14974, 0.08682),
# elbow (0.1812, -0.015, 0.00013) further, the forearm (0.150 + 0.025 m) pitched up by
# 0.157079 rad (9°).
_FOREARM = 0.175 * np.array([np.cos(0.157079), 0.0, np.sin(0.157079)])
_UPPER = np.array([0.1812, -0.015, 0.00013])
_SHOULDER = np.array([-0.00002 - 0.057, -0.14974, 0.820 + 0.08682])


@pytest.fixture(scope="module")
def pepper() -> Iterator[PepperModel]:
    client = pybullet.connect(pybullet.DIRECT)
    yield load_pepper(client)
    pybullet.disconnect(client)


def test_zero_pose_by_hand() -> None:
    expected = _SHOULDER + _UPPER + _FOREARM
    assert hand_positions(np.zeros(5), STRAIGHT)[0] == pytest.approx(expected, abs=1e-9)


def test_arm_hanging_down_by_hand() -> None:
    # RShoulderPitch = +90° turns the whole arm from forward (+x) to down (-z).
    v = _UPPER + _FOREARM
    expected = _SHOULDER + np.array([v[2], v[1], -v[0]])
    q = [np.pi / 2, 0.0, 0.0, 0.0, 0.0]
    assert hand_positions(q, STRAIGHT)[0] == pytest.approx(expected, abs=1e-9)


def test_elbow_yaw_alone_does_not_move_a_straight_arm_hand_off_its_axis() -> None:
    # With the elbow straight, the hand lies on the elbow-yaw axis: yaw leaves it in place.
    q0 = hand_positions([0.0, 0.0, 0.0, 0.0, 0.0], STRAIGHT)[0]
    q1 = hand_positions([0.0, 0.0, 1.2, 0.0, 0.9], STRAIGHT)[0]
    assert q1 == pytest.approx(q0, abs=1e-9)
    bent = hand_positions([0.0, 0.0, 1.2, 1.0, 0.0], STRAIGHT)[0]
    assert np.linalg.norm(bent - q0) > 0.05


def test_hand_opening_moves_neither_the_hand_point_nor_its_frame() -> None:
    q = np.array([[0.3, -0.2, 1.0, 0.5, -1.0]])
    with_hand = np.concatenate([q, [[0.9]]], axis=1)
    for ours, theirs in zip(hand_poses(with_hand), hand_poses(q), strict=True):
        assert ours == pytest.approx(theirs)


def test_matches_pybullet_link_state(pepper: PepperModel) -> None:
    rng = np.random.default_rng(7)
    for posture, base_x in ((STRAIGHT, 0.0), (RECORDED_POSTURE, 0.0), (LegPosture(0.2, -0.3), 1.4)):
        pepper.set_posture(posture)
        pepper.set_base_x(base_x)
        for _ in range(10):
            q = rng.uniform(-1.5, 1.5, size=5)
            pepper.set_arm(q)
            numpy_hand = hand_positions(q, posture, base_x)[0]
            assert pepper.link_position() == pytest.approx(numpy_hand, abs=1e-6)


def test_orientation_matches_pybullet(pepper: PepperModel) -> None:
    pepper.set_posture(RECORDED_POSTURE)
    pepper.set_base_x(0.0)
    q = np.array([-0.8, -0.3, 1.4, 0.9, -1.2])
    pepper.set_arm(q)
    state = pybullet.getLinkState(
        pepper.body, pepper.links["r_gripper"], physicsClientId=pepper.client
    )
    rotation = np.array(pybullet.getMatrixFromQuaternion(state[5])).reshape(3, 3)
    assert hand_poses(q)[1][0] == pytest.approx(rotation, abs=1e-6)


def test_naoqi_angles_round_trip() -> None:
    _, rotation = hand_poses(np.random.default_rng(1).uniform(-1, 1, size=(20, 5)))
    wx, wy, wz = rotation_to_naoqi_angles(rotation).T
    for r, a, b, c in zip(rotation, wx, wy, wz, strict=True):
        rebuilt = _rz(c) @ _ry(b) @ _rx(a)
        assert rebuilt == pytest.approx(r, abs=1e-9)


def _rx(a: float) -> np.ndarray:
    return np.array([[1, 0, 0], [0, np.cos(a), -np.sin(a)], [0, np.sin(a), np.cos(a)]])


def _ry(a: float) -> np.ndarray:
    return np.array([[np.cos(a), 0, np.sin(a)], [0, 1, 0], [-np.sin(a), 0, np.cos(a)]])


def _rz(a: float) -> np.ndarray:
    return np.array([[np.cos(a), -np.sin(a), 0], [np.sin(a), np.cos(a), 0], [0, 0, 1]])


@needs_shared
def test_reproduces_the_recorded_hand_poses(paper_throws: list[Demonstration]) -> None:
    """FK of the recorded joints against the recorded hand (FRAME_ROBOT, floor origin)."""
    errors = np.concatenate(
        [np.linalg.norm(hand_positions(t.joints) - t.hand[:, :3], axis=1) for t in paper_throws]
    )
    assert np.median(errors) < 0.010
    assert np.percentile(errors, 90) < 0.025
    straight = np.concatenate(
        [
            np.linalg.norm(hand_positions(t.joints, STRAIGHT) - t.hand[:, :3], axis=1)
            for t in paper_throws
        ]
    )
    assert np.median(errors) < 0.5 * np.median(straight)
    poses = hand_trajectory(paper_throws[0].joints)
    rotation_error = []
    for ours, recorded in zip(poses[5:], paper_throws[0].hand[5:], strict=True):
        a = _rz(ours[5]) @ _ry(ours[4]) @ _rx(ours[3])
        b = _rz(recorded[5]) @ _ry(recorded[4]) @ _rx(recorded[3])
        rotation_error.append(np.degrees(np.arccos(np.clip((np.trace(a.T @ b) - 1) / 2, -1, 1))))
    assert np.median(rotation_error) < 4.0


def test_posture_fit_recovers_a_known_posture() -> None:
    truth = LegPosture(knee_pitch=0.05, hip_pitch=-0.12)
    rng = np.random.default_rng(3)
    joints = [rng.uniform(-1.2, 1.2, size=(30, 6)) for _ in range(4)]
    hands = [hand_positions(q, truth) for q in joints]
    fit = fit_leg_posture(joints, hands)
    assert fit.posture.knee_pitch == pytest.approx(0.05, abs=1e-6)
    assert fit.posture.hip_pitch == pytest.approx(-0.12, abs=1e-6)
    assert fit.median_error_m < 1e-6


@needs_shared
def test_recorded_posture_is_the_fitted_one(paper_throws: list[Demonstration]) -> None:
    fit = fit_leg_posture([t.joints for t in paper_throws], [t.hand for t in paper_throws])
    assert fit.posture.knee_pitch == pytest.approx(RECORDED_POSTURE.knee_pitch, abs=1e-3)
    assert fit.posture.hip_pitch == pytest.approx(RECORDED_POSTURE.hip_pitch, abs=1e-3)
