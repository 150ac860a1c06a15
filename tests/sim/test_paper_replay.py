"""Replays of the paper's recorded throws (run only when ../shared holds the recordings)."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.stats import spearmanr

from demoshape.analysis.paper_data import Demonstration
from demoshape.sim.calibration import fit_sample_period
from demoshape.sim.release import SAMPLE_PERIOD_S, ReleaseRule
from demoshape.sim.rollout import BallisticSimulator, ThrowConfig, closed_form_landing_distance
from shared_data import needs_shared


@needs_shared
def test_reads_every_recorded_throw(paper_throws: list[Demonstration]) -> None:
    assert len(paper_throws) == 2 * 17 * 12
    assert all(t.joints.shape == (30, 6) and t.hand.shape == (30, 6) for t in paper_throws)


@needs_shared
def test_replayed_throws_land_in_a_plausible_range(
    paper_throws: list[Demonstration], simulator: BallisticSimulator
) -> None:
    sample = paper_throws[::8]
    simulated = np.array([simulator.landing_distance(t.joints) for t in sample])
    measured = np.array([t.landing_distance for t in sample])
    assert np.all(np.isfinite(simulated))
    assert np.mean((simulated > 0.0) & (simulated < 3.0)) > 0.9
    assert abs(np.median(simulated - measured)) < 0.1
    assert spearmanr(simulated, measured)[0] > 0.15


@needs_shared
def test_the_time_base_is_the_calibrated_one(paper_throws: list[Demonstration]) -> None:
    fit = fit_sample_period(
        [t.joints for t in paper_throws], [t.landing_distance for t in paper_throws]
    )
    assert fit.period_s == pytest.approx(SAMPLE_PERIOD_S, rel=0.01)
    assert fit.median_abs_error_m < 0.25
    assert abs(fit.median_error_m) < 0.05


@needs_shared
def test_releasing_at_the_last_sample_cannot_explain_the_recordings(
    paper_throws: list[Demonstration],
) -> None:
    last = ThrowConfig(rule=ReleaseRule.LAST_SAMPLE)
    landings = [closed_form_landing_distance(t.joints, last) for t in paper_throws[::4]]
    assert np.median(landings) < 0.3 < np.median([t.landing_distance for t in paper_throws])


def test_calibration_recovers_a_known_period() -> None:
    from demoshape.sim.parametric import swing_trajectory

    trajectories = [swing_trajectory(e) for e in (0.3, 0.5, 0.7, 0.9, 1.0)]
    truth = ThrowConfig(period_s=0.09)
    landings = [closed_form_landing_distance(q, truth) for q in trajectories]
    fit = fit_sample_period(trajectories, landings)
    assert fit.period_s == pytest.approx(0.09, rel=1e-3)
    assert fit.median_abs_error_m < 1e-3
