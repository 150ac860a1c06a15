"""Simulated human teachers of the ball-throwing task (paper §IV-B), seeded.

A teacher has a preferred (natural) landing distance, a bias and a spread. Asked to hit a
target area (active collection), they aim at its distance; otherwise (natural collection)
they aim at their comfortable distance inside the valid area. The realised intent is the aim
plus the bias plus Gaussian noise; the teacher then produces the parametric throw
(:mod:`demoshape.sim.parametric`) in their own style whose ball lands there, and the throw is
flown in pybullet. A teacher throws along its throw configuration's task direction, in that task's
style (:func:`~demoshape.sim.parametric.style_for`).

Population defaults: the natural distance is drawn from N(1.00 m, 0.13 m) and the natural
spread is 0.14 m, the mean and the spread of the 17 participants' natural-condition means
and within-participant standard deviation in the paper's forward data (rounded). The aiming
spread (0.10 m) and the bias scale (0.05 m) are assumptions.
"""

from __future__ import annotations

import math
import zlib
from dataclasses import dataclass, replace

import numpy as np
from numpy.typing import NDArray

from demoshape.sim.kinematics import hand_trajectory
from demoshape.sim.parametric import (
    FORWARD_STYLE,
    ThrowStyle,
    effort_for_distance,
    style_for,
    swing_trajectory,
)
from demoshape.sim.resource import PybulletResource
from demoshape.sim.tasks import CALIBRATIONS, ThrowConfig
from demoshape.sim.throw_simulator import DEFAULT_CONFIG, BallisticSimulator

VALID_RANGE_M = (0.3, 1.5)
"""The valid landing area of both tasks (§IV-B.1)."""


@dataclass(frozen=True)
class TeacherProfile:
    """A teacher's habits: comfortable distance, bias, spreads (m) and throwing style."""

    natural_distance_m: float = 1.0
    bias_m: float = 0.0
    natural_spread_m: float = 0.14
    aim_spread_m: float = 0.10
    style: ThrowStyle = FORWARD_STYLE

    def __post_init__(self) -> None:
        for name in ("natural_distance_m", "bias_m", "natural_spread_m", "aim_spread_m"):
            if not math.isfinite(getattr(self, name)):
                raise ValueError(f"{name} must be finite")
        if self.natural_spread_m < 0 or self.aim_spread_m < 0:
            raise ValueError("spreads must not be negative")


def draw_profile(rng: np.random.Generator, style: ThrowStyle = FORWARD_STYLE) -> TeacherProfile:
    """A teacher drawn from the population described in the module docstring, throwing in a
    personal variant of ``style``."""
    low, high = VALID_RANGE_M
    natural = float(np.clip(rng.normal(1.0, 0.13), low + 0.1, high - 0.1))
    personal = replace(
        style,
        shoulder_pitch_rad=style.shoulder_pitch_rad + float(rng.uniform(-0.08, 0.08)),
        elbow_roll_rad=style.elbow_roll_rad + float(rng.uniform(-0.08, 0.08)),
        swing_start=int(rng.integers(4, 14)),
    )
    return TeacherProfile(
        natural_distance_m=natural, bias_m=float(rng.normal(0.0, 0.05)), style=personal
    )


@dataclass(frozen=True)
class Throw:
    """A demonstration: joints (30 x 6), hand poses (30 x 6, as recorded), where it landed.

    ``intended_distance_m`` is where the teacher meant the ball to land (aim, bias, noise).
    """

    joint_trajectory: NDArray[np.float64]
    hand_trajectory: NDArray[np.float64]
    landing_distance_m: float
    intended_distance_m: float


class SimulatedTeacher(PybulletResource):
    """A seeded teacher who demonstrates throws; same seed and calls, same throws.

    Without a ``profile`` one is drawn from the population (:func:`draw_profile`) with the
    teacher's own generator. ``demonstrate(d)`` is an active-collection throw at a target
    area ``d`` metres in front of the robot; ``demonstrate(None)`` a natural one into the
    valid area, at the teacher's comfortable distance (drawn inside [0.4 m, 1.4 m]).
    """

    def __init__(
        self,
        seed: int,
        profile: TeacherProfile | None = None,
        config: ThrowConfig = DEFAULT_CONFIG,
    ) -> None:
        self._rng = np.random.default_rng(seed)
        self.profile = (
            profile if profile is not None else draw_profile(self._rng, style_for(config))
        )
        self.config = config
        self._simulator = BallisticSimulator(config)

    def intended_distance(self, target_distance_m: float | None) -> float:
        """Draw where the next throw is meant to land: at the target, or where comfortable."""
        p = self.profile
        if target_distance_m is None:
            aim, spread = p.natural_distance_m, p.natural_spread_m
        else:
            if not math.isfinite(target_distance_m):
                raise ValueError("the target distance must be finite")
            aim, spread = target_distance_m, p.aim_spread_m
        return float(aim + p.bias_m + self._rng.normal(0.0, spread))

    def demonstrate(self, target_distance_m: float | None = None) -> Throw:
        """One throw aimed at ``target_distance_m`` (m from the robot), or a natural one."""
        return self.throw_to(self.intended_distance(target_distance_m))

    def throw_to(self, intended_distance_m: float) -> Throw:
        """The throw meant to land ``intended_distance_m`` along the task (no noise added):
        the teacher's style at the effort whose ball lands there, clipped to the style's
        reach (:func:`~demoshape.sim.parametric.landing_range`)."""
        if not math.isfinite(intended_distance_m):
            raise ValueError("the intended distance must be finite")
        intended = float(intended_distance_m)
        effort = effort_for_distance(intended, self.profile.style, self.config)
        joints = swing_trajectory(effort, self.profile.style)
        outcome = self._simulator.throw(joints)
        return Throw(
            joint_trajectory=joints,
            hand_trajectory=hand_trajectory(joints, self.config.posture),
            landing_distance_m=outcome.landing_distance_m,
            intended_distance_m=intended,
        )

    def close(self) -> None:
        """Release the teacher's pybullet client."""
        self._simulator.close()


class TaskTeachers(PybulletResource):
    """One person's simulated teacher per task, each throwing along its task's direction.

    The teacher of a task is seeded from ``seed`` and the task's name, so it does not depend
    on the order the tasks come in; a task the simulator has no calibrated throw for (a
    protocol's own task) gets the forward throw.
    """

    def __init__(self, seed: int) -> None:
        self._seed = seed
        self._teachers: dict[str, SimulatedTeacher] = {}

    def for_task(self, task: str | None) -> SimulatedTeacher:
        """The teacher of ``task`` (the forward one for ``None``)."""
        name = task or "forward"
        if name not in self._teachers:
            config = CALIBRATIONS[name].config if name in CALIBRATIONS else DEFAULT_CONFIG
            entropy = [self._seed, zlib.crc32(name.encode())]
            seed = int(np.random.SeedSequence(entropy).generate_state(1)[0])
            self._teachers[name] = SimulatedTeacher(seed, config=config)
        return self._teachers[name]

    def close(self) -> None:
        """Release every teacher's pybullet client."""
        for teacher in self._teachers.values():
            teacher.close()
        self._teachers.clear()
