"""Simulated teachers: seeded, aiming at the target when asked, comfortable otherwise."""

from __future__ import annotations

import numpy as np
import pytest

from demoshape.sim.kinematics import hand_trajectory
from demoshape.sim.teacher import SimulatedTeacher, TaskTeachers, TeacherProfile, draw_profile


def test_same_seed_same_teacher_and_throws() -> None:
    with SimulatedTeacher(11) as a, SimulatedTeacher(11) as b:
        assert a.profile == b.profile
        for target in (None, 0.5, 1.3):
            x, y = a.demonstrate(target), b.demonstrate(target)
            assert np.array_equal(x.joint_trajectory, y.joint_trajectory)
            assert x.landing_distance_m == y.landing_distance_m


def test_different_seeds_differ() -> None:
    with SimulatedTeacher(1) as a, SimulatedTeacher(2) as b:
        assert a.profile != b.profile
        assert a.demonstrate().landing_distance_m != b.demonstrate().landing_distance_m


def test_a_throw_is_complete_and_consistent() -> None:
    with SimulatedTeacher(5) as teacher:
        throw = teacher.demonstrate(0.9)
    assert throw.joint_trajectory.shape == (30, 6)
    assert throw.hand_trajectory.shape == (30, 6)
    assert throw.hand_trajectory == pytest.approx(hand_trajectory(throw.joint_trajectory))
    assert throw.landing_distance_m == pytest.approx(throw.intended_distance_m, abs=0.01)


def test_active_throws_centre_on_the_target_plus_bias() -> None:
    profile = TeacherProfile(natural_distance_m=1.2, bias_m=0.08, aim_spread_m=0.1)
    with SimulatedTeacher(3, profile) as teacher:
        landings = np.array([teacher.demonstrate(0.5).landing_distance_m for _ in range(60)])
    assert landings.mean() == pytest.approx(0.58, abs=0.04)
    assert landings.std() == pytest.approx(0.1, abs=0.04)


def test_natural_throws_centre_on_the_comfortable_distance() -> None:
    profile = TeacherProfile(natural_distance_m=1.1, bias_m=0.0, natural_spread_m=0.05)
    with SimulatedTeacher(4, profile) as teacher:
        landings = np.array([teacher.demonstrate(None).landing_distance_m for _ in range(40)])
    assert landings.mean() == pytest.approx(1.1, abs=0.03)
    assert landings.std() < 0.08


def test_population_profiles_are_plausible() -> None:
    rng = np.random.default_rng(0)
    profiles = [draw_profile(rng) for _ in range(200)]
    naturals = np.array([p.natural_distance_m for p in profiles])
    assert np.all((naturals >= 0.4) & (naturals <= 1.4))
    assert naturals.mean() == pytest.approx(1.0, abs=0.05)
    assert len({p.style for p in profiles}) > 100


def test_rejects_bad_profiles_and_targets() -> None:
    with pytest.raises(ValueError, match="spread"):
        TeacherProfile(aim_spread_m=-0.1)
    with pytest.raises(ValueError, match="finite"):
        TeacherProfile(bias_m=float("nan"))
    with SimulatedTeacher(0) as teacher, pytest.raises(ValueError, match="finite"):
        teacher.demonstrate(float("inf"))


def test_each_task_has_its_own_teacher_throwing_along_the_task() -> None:
    with TaskTeachers(7) as first, TaskTeachers(7) as second:
        backward = first.for_task("backward")
        assert backward.config.direction == -1
        assert first.for_task("forward").config.direction == 1
        assert first.for_task("my-own-task").config.direction == 1
        assert first.for_task("backward") is backward
        # the same person whatever order the tasks come in
        assert second.for_task("backward").profile == backward.profile
        throw = backward.throw_to(1.2)
        assert throw.landing_distance_m == pytest.approx(1.2, abs=0.02)
        assert np.diff(throw.hand_trajectory[:, 0]).min() < -0.05  # the hand swings back
