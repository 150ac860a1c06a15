"""Each task's calibrated throw replays the paper's recordings as its calibration says."""

from __future__ import annotations

from functools import cache

import numpy as np
import pytest

from demoshape.experiments.paper_replay import recorded_throws
from demoshape.sim.calibration import fit_release
from demoshape.sim.kinematics import hand_positions
from demoshape.sim.parametric import swing_trajectory
from demoshape.sim.release import ReleaseModel
from demoshape.sim.replay import RecordedThrow, cross_validated_replay, fidelity, replay
from demoshape.sim.tasks import ReplayFidelity, ThrowConfig, calibration
from demoshape.sim.throw_simulator import closed_form_landing_distance
from support.shared_data import PAPER_DATA, needs_shared

TASKS = ("forward", "backward")


@cache
def recorded(task: str) -> tuple[RecordedThrow, ...]:
    """The main participants' throws of both conditions (pilots excluded)."""
    return tuple(recorded_throws(PAPER_DATA, task))


def _measured(task: str) -> np.ndarray:
    return np.array([t.landing_distance_m for t in recorded(task)])


def meets_the_floors(task: str, result: ReplayFidelity) -> bool:
    """The issue's floors: backward mean within 0.15 m, no negative landing, r >= 0.2;
    forward r >= 0.38 and MAE <= 0.25 m."""
    if task == "backward":
        close = abs(result.simulated_mean_m - result.measured_mean_m) <= 0.15
        return close and result.negative == 0 and result.correlation >= 0.2
    return result.correlation >= 0.38 and result.mae_m <= 0.25


def _same(recorded_fidelity: ReplayFidelity, measured: ReplayFidelity) -> None:
    assert measured.throws == recorded_fidelity.throws == 408
    for name in ("measured_mean_m", "simulated_mean_m", "mae_m", "correlation"):
        assert getattr(measured, name) == pytest.approx(getattr(recorded_fidelity, name), abs=2e-3)
    assert measured.negative == recorded_fidelity.negative


@needs_shared
@pytest.mark.parametrize("task", TASKS)
def test_the_calibration_is_the_fit_of_the_recordings(task: str) -> None:
    throws = recorded(task)
    config = calibration(task).config
    paths = [hand_positions(t.joints, config.posture) for t in throws]
    fitted = fit_release(paths, _measured(task), config.direction)
    packaged = config.release
    assert fitted.period_s == pytest.approx(packaged.period_s, rel=0.01)
    assert fitted.push_speed_m_s == pytest.approx(packaged.push_speed_m_s, abs=0.01)
    assert fitted.elevation_rad == pytest.approx(packaged.elevation_rad, abs=0.01)


@needs_shared
@pytest.mark.parametrize("task", TASKS)
def test_replaying_in_pybullet_gives_the_recorded_fidelity_and_meets_the_floors(task: str) -> None:
    entry = calibration(task)
    measured = fidelity(_measured(task), replay(recorded(task), entry.config))
    _same(entry.in_sample, measured)
    assert meets_the_floors(task, measured)


@needs_shared
@pytest.mark.parametrize("task", TASKS)
def test_the_floors_hold_for_participants_the_fit_has_not_seen(task: str) -> None:
    entry = calibration(task)
    measured = fidelity(_measured(task), cross_validated_replay(recorded(task), entry.config))
    _same(entry.cross_validated, measured)
    assert meets_the_floors(task, measured)


@needs_shared
def test_the_old_forward_release_fails_the_backward_floors() -> None:
    """Released along +x, as before the tasks had directions, backward throws land nowhere
    near their measurements: the floors can tell a wrong simulator."""
    forward_release = calibration("forward").config
    result = fidelity(_measured("backward"), replay(recorded("backward"), forward_release))
    assert not meets_the_floors("backward", result)


@pytest.mark.parametrize("direction", [1, -1])
def test_the_fit_recovers_a_known_release(direction: int) -> None:
    truth = ThrowConfig(ReleaseModel(0.12, push_speed_m_s=0.6, direction=direction))
    style_sign = 1 if direction > 0 else -1
    trajectories = [swing_trajectory(e) for e in np.linspace(0.2, 1.0, 12)]
    if style_sign < 0:
        trajectories = [q[::-1].copy() for q in trajectories]
    landings = [closed_form_landing_distance(q, truth) for q in trajectories]
    paths = [hand_positions(q) for q in trajectories]
    fitted = fit_release(paths, landings, direction)
    assert fitted.period_s == pytest.approx(0.12, rel=0.02)
    assert fitted.push_speed_m_s == pytest.approx(0.6, abs=0.03)
