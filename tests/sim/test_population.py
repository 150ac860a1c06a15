"""The fitted teacher population and the teachers' response to guidance."""

import math

import numpy as np
import pytest

from demoshape.core.binning import Binning
from demoshape.core.teacher import response_probabilities
from demoshape.sim.population import (
    PAPER_POPULATIONS,
    Population,
    TeacherTraits,
    fit_population,
)
from support.shared_data import PAPER_DATA, needs_shared

BINNING = Binning(0.3, 1.5, 0.2)


def test_the_fit_recovers_a_known_population_from_synthetic_landings() -> None:
    rng = np.random.default_rng(1)
    preferred = rng.normal(1.1, 0.15, 3000)
    spreads = rng.lognormal(math.log(0.12), 0.4, 3000)
    landings = [rng.normal(p, s, 200) for p, s in zip(preferred, spreads, strict=True)]
    fitted = fit_population(landings)
    assert fitted.preferred_mean_m == pytest.approx(1.1, abs=0.01)
    assert fitted.preferred_sd_m == pytest.approx(0.15, abs=0.01)
    assert fitted.spread_log_mean == pytest.approx(math.log(0.12), abs=0.02)
    assert fitted.spread_log_sd == pytest.approx(0.4, abs=0.02)
    assert fitted.participants == 3000


def test_the_fit_refuses_what_it_cannot_fit() -> None:
    with pytest.raises(ValueError, match="at least 2 participants"):
        fit_population([[1.0, 1.1]])
    with pytest.raises(ValueError, match="no spread"):
        fit_population([[1.0, 1.0], [0.9, 1.1]])
    with pytest.raises(ValueError, match="finite"):
        fit_population([[1.0, math.nan], [0.9, 1.1]])


def test_drawn_teachers_follow_the_population_and_the_guidance_assumptions() -> None:
    population = Population(1.0, 0.1, math.log(0.15), 0.3, 0.5, 17)
    teachers = population.draw(20_000, np.random.default_rng(2))
    preferred = np.array([t.preferred_m for t in teachers])
    spread = np.array([t.spread_m for t in teachers])
    bias = np.array([t.bias for t in teachers])
    sigma = np.array([t.sigma for t in teachers])
    assert preferred.mean() == pytest.approx(1.0, abs=0.005)
    assert preferred.std() == pytest.approx(0.1, abs=0.005)
    assert np.median(spread) == pytest.approx(0.15, rel=0.02)
    assert spread.max() <= 0.5
    assert bias.mean() == pytest.approx(0.0, abs=0.01)
    assert bias.std() == pytest.approx(0.5, abs=0.01)
    assert sigma.min() >= 0.3 and sigma.max() <= 1.0
    assert sigma.mean() == pytest.approx(0.65, abs=0.01)


def test_same_seed_same_teachers() -> None:
    population = PAPER_POPULATIONS["forward"]
    first = population.draw(17, np.random.default_rng(3))
    assert first == population.draw(17, np.random.default_rng(3))
    assert first != population.draw(17, np.random.default_rng(4))


@pytest.mark.parametrize(("bias", "sigma"), [(0.0, 0.5), (1.0, 0.3), (-0.7, 1.0)])
def test_the_realised_interval_follows_the_teacher_model(bias: float, sigma: float) -> None:
    teacher = TeacherTraits(preferred_m=1.0, spread_m=0.1, bias=bias, sigma=sigma)
    rng = np.random.default_rng(5)
    aim = 2.5  # the centre of interval 2
    distances = np.array([teacher.guided_distance(aim, BINNING, rng) for _ in range(6000)])
    assert np.all((distances >= 0.3) & (distances <= 1.5))
    observed = np.bincount(BINNING.index(distances), minlength=6) / distances.size
    expected = response_probabilities(aim, sigma, 6, bias=bias)
    assert observed == pytest.approx(expected, abs=0.02)


def test_a_bias_of_one_interval_moves_the_landing_one_interval_on() -> None:
    rng = np.random.default_rng(6)
    teacher = TeacherTraits(preferred_m=1.0, spread_m=0.1, bias=1.0, sigma=0.3)
    distances = [teacher.guided_distance(1.5, BINNING, rng) for _ in range(2000)]
    # Aimed at interval 1's centre (0.6 m), the mean lands at interval 2's (0.8 m).
    assert float(np.mean(distances)) == pytest.approx(0.8, abs=0.01)


def test_natural_throws_are_drawn_around_the_preferred_distance() -> None:
    rng = np.random.default_rng(7)
    teacher = TeacherTraits(preferred_m=1.2, spread_m=0.15, bias=1.0, sigma=0.3)
    distances = np.array([teacher.natural_distance(rng) for _ in range(20_000)])
    assert distances.mean() == pytest.approx(1.2, abs=0.005)
    assert distances.std() == pytest.approx(0.15, abs=0.005)


@needs_shared
@pytest.mark.parametrize("task", ["forward", "backward"])
def test_the_stored_fit_is_the_fit_of_the_papers_natural_landings(task: str) -> None:
    from demoshape.analysis.paper_data import read_paper_data

    participants = read_paper_data(PAPER_DATA / task).condition("natural")
    fitted = fit_population([p.landing_distances for p in participants])
    stored = PAPER_POPULATIONS[task]
    assert fitted.participants == stored.participants == 17
    for name in ("preferred_mean_m", "preferred_sd_m", "spread_log_mean", "spread_log_sd"):
        assert getattr(fitted, name) == pytest.approx(getattr(stored, name), abs=5e-5)
    assert fitted.spread_max_m == pytest.approx(stored.spread_max_m, abs=5e-5)
