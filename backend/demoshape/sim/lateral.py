"""The simulated teacher's lateral behaviour: a stated model, since the pybullet throw is planar.

The simulator flies a throw in the robot's sagittal plane, so it gives the landing distance
only. Over two features the landing's lateral offset from the throw line (+ to the robot's
left) is drawn from this model instead: each teacher has a lateral bias ~ N(0, 0.03 m); asked
to aim at an offset (active collection) they land at it plus the bias plus N(0, 0.06 m);
otherwise (natural collection) at the bias plus N(0, 0.10 m), around the throw line. All three
spreads are assumptions, not measurements (the paper records no lateral offsets): the price is
that a 2-D study simulated here says what the planner does against this model, not against
people. The offset is independent of the distance, as the 2-D teacher model of
:mod:`demoshape.core.grid` assumes.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

BIAS_SCALE_M = 0.03
NATURAL_SPREAD_M = 0.10
AIM_SPREAD_M = 0.06


@dataclass(frozen=True)
class LateralProfile:
    """A teacher's lateral habits (m): their bias and their spreads, natural and aimed."""

    bias_m: float = 0.0
    natural_spread_m: float = NATURAL_SPREAD_M
    aim_spread_m: float = AIM_SPREAD_M

    def __post_init__(self) -> None:
        for name in ("bias_m", "natural_spread_m", "aim_spread_m"):
            if not math.isfinite(getattr(self, name)):
                raise ValueError(f"{name} must be finite")
        if self.natural_spread_m < 0 or self.aim_spread_m < 0:
            raise ValueError("spreads must not be negative")


def draw_lateral_profile(rng: np.random.Generator) -> LateralProfile:
    """A teacher's lateral habits drawn from the population the module docstring states."""
    return LateralProfile(bias_m=float(rng.normal(0.0, BIAS_SCALE_M)))


def lateral_offset(
    profile: LateralProfile, target_offset_m: float | None, rng: np.random.Generator
) -> float:
    """Where a throw lands sideways: around ``target_offset_m`` when asked to aim there,
    around the throw line otherwise (``None``)."""
    if target_offset_m is None:
        return float(profile.bias_m + rng.normal(0.0, profile.natural_spread_m))
    if not math.isfinite(target_offset_m):
        raise ValueError("the target offset must be finite")
    return float(target_offset_m + profile.bias_m + rng.normal(0.0, profile.aim_spread_m))


class LateralTeachers:
    """One person's lateral habits per task, seeded apart from their throws (so that a study
    over one feature throws exactly as before)."""

    def __init__(self, seed: int) -> None:
        self._rng = np.random.default_rng([seed, 0x1A7E])
        self._profiles: dict[str, LateralProfile] = {}

    def offset(self, task: str | None, target_offset_m: float | None) -> float:
        """The next throw's lateral offset in ``task`` (see :func:`lateral_offset`)."""
        name = task or "forward"
        if name not in self._profiles:
            self._profiles[name] = draw_lateral_profile(self._rng)
        return lateral_offset(self._profiles[name], target_offset_m, self._rng)
