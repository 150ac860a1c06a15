"""The simulated teacher's lateral model: seeded, around the aim or the throw line."""

from __future__ import annotations

import numpy as np
import pytest

from demoshape.sim.lateral import (
    AIM_SPREAD_M,
    NATURAL_SPREAD_M,
    LateralProfile,
    LateralTeachers,
    lateral_offset,
)


def test_offsets_lie_around_the_aim_or_the_throw_line() -> None:
    rng = np.random.default_rng(0)
    profile = LateralProfile(bias_m=0.02)
    aimed = np.array([lateral_offset(profile, 0.2, rng) for _ in range(4000)])
    natural = np.array([lateral_offset(profile, None, rng) for _ in range(4000)])
    assert aimed.mean() == pytest.approx(0.22, abs=0.005)
    assert aimed.std() == pytest.approx(AIM_SPREAD_M, rel=0.05)
    assert natural.mean() == pytest.approx(0.02, abs=0.008)
    assert natural.std() == pytest.approx(NATURAL_SPREAD_M, rel=0.05)


def test_same_seed_same_offsets_and_each_task_its_own_habit() -> None:
    first, second = LateralTeachers(3), LateralTeachers(3)
    calls = [("forward", 0.2), ("backward", None), ("forward", None)]
    assert [first.offset(*c) for c in calls] == [second.offset(*c) for c in calls]
    assert LateralTeachers(4).offset("forward", 0.2) != LateralTeachers(3).offset("forward", 0.2)


@pytest.mark.parametrize("field", ["bias_m", "natural_spread_m", "aim_spread_m"])
def test_a_profile_is_finite_and_spreads_not_negative(field: str) -> None:
    with pytest.raises(ValueError):
        LateralProfile(**{field: float("nan")})
    if field != "bias_m":
        with pytest.raises(ValueError):
            LateralProfile(**{field: -0.1})
    with pytest.raises(ValueError, match="finite"):
        lateral_offset(LateralProfile(), float("inf"), np.random.default_rng(0))
