"""A teacher of the fitted population (:mod:`.population`) who throws in pybullet.

Each throw is meant to land at the distance the teacher's traits give (their natural habit,
or their response to the robot's guidance); the parametric throw of the teacher's own style
whose ball lands exactly there (:meth:`~demoshape.sim.teacher.SimulatedTeacher.throw_to`, with
the task's calibrated throw and style, :mod:`demoshape.sim.tasks`) is then flown in pybullet,
so the measured landing differs from the intended one only by the flight's drag and by the
style's reach (an intended distance beyond it is thrown at full effort). Styles vary around
the task's as :func:`demoshape.sim.teacher.draw_profile` varies them (release pose +-0.08 rad,
swing start).
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from demoshape.core.binning import Binning
from demoshape.sim.parametric import ThrowStyle, task_style
from demoshape.sim.population import TeacherTraits
from demoshape.sim.resource import PybulletResource
from demoshape.sim.tasks import CALIBRATIONS, ThrowConfig, task_config
from demoshape.sim.teacher import SimulatedTeacher, TeacherProfile, Throw

TASKS = tuple(CALIBRATIONS)
"""The tasks whose throw the simulator is calibrated for."""


def task_throw(task: str) -> tuple[ThrowConfig, ThrowStyle]:
    """The calibrated throw and the parametric style of ``task`` (``ValueError`` for a task
    the simulator is not calibrated for)."""
    return task_config(task), task_style(task)


def jittered_style(base: ThrowStyle, rng: np.random.Generator) -> ThrowStyle:
    """A teacher's own style around ``base`` (module docstring)."""
    return replace(
        base,
        shoulder_pitch_rad=base.shoulder_pitch_rad + float(rng.uniform(-0.08, 0.08)),
        elbow_roll_rad=base.elbow_roll_rad + float(rng.uniform(-0.08, 0.08)),
        swing_start=int(rng.integers(4, 14)),
    )


class PopulationTeacher(PybulletResource):
    """A seeded teacher with ``traits`` who throws ``task``'s throw; same seed, same throws."""

    def __init__(self, traits: TeacherTraits, seed: int, task: str = "forward") -> None:
        config, base = task_throw(task)
        self._rng = np.random.default_rng(seed)
        self.traits = traits
        style = jittered_style(base, self._rng)
        # The traits draw the intended distance; the profile only carries the style.
        profile = TeacherProfile(
            natural_distance_m=traits.preferred_m,
            bias_m=0.0,
            natural_spread_m=0.0,
            aim_spread_m=0.0,
            style=style,
        )
        self._thrower = SimulatedTeacher(seed, profile, config)

    def demonstrate(self, aim: float | None, binning: Binning) -> Throw:
        """A throw aimed at position ``aim`` (interval units of ``binning``), or a natural one."""
        if aim is None:
            intended = self.traits.natural_distance(self._rng)
        else:
            intended = self.traits.guided_distance(aim, binning, self._rng)
        return self._thrower.throw_to(intended)

    def close(self) -> None:
        """Release the pybullet client."""
        self._thrower.close()
