import numpy as np
import pytest

from demoshape.core.teacher import response_probabilities, transition_matrix
from demoshape.planning.adaptive import AdaptivePlanner, OraclePlanner, aim_grid
from demoshape.planning.base import Observation, PlannerDecision, decide
from demoshape.planning.collection_episodes import SimulatedTeacher, collect_active
from demoshape.planning.exact import ExactPlanner, solve
from demoshape.planning.induction import backward_induction
from demoshape.planning.problem import CollectionProblem
from demoshape.planning.teacher_estimation import TeacherPosterior

PAPER = CollectionProblem((2,) * 6, 0.5)


def test_aim_grid_spans_the_range_with_a_margin() -> None:
    grid = aim_grid(6)
    assert grid[0] == pytest.approx(-1.0) and grid[-1] == pytest.approx(7.0)
    np.testing.assert_allclose(np.diff(grid), 0.1)
    assert aim_grid(6, 0.5, 5.5).size == 51
    with pytest.raises(ValueError):
        aim_grid(6, 3.0, 2.0)


def test_prior_predictive_is_close_to_the_fixed_model_at_interval_centres() -> None:
    posterior = TeacherPosterior(6, 0.5, truncated=True)
    predictive = posterior.predictive(np.arange(6) + 0.5)
    np.testing.assert_allclose(predictive.sum(axis=1), 1.0)
    assert np.all(np.argmax(predictive, axis=1) == np.arange(6))
    belief = posterior.belief()
    assert belief.bias_mean == pytest.approx(0.0, abs=1e-9)
    assert belief.observations == 0


@pytest.mark.parametrize("truncated", [True, False])
def test_posterior_recovers_a_biased_teacher(truncated: bool) -> None:
    rng = np.random.default_rng(4)
    bias, spread = 0.7, 0.4
    aims = rng.uniform(1.0, 5.0, 40)
    positions = aims + bias + rng.normal(0, spread, aims.size)
    if truncated:
        keep = (positions >= 0) & (positions <= 6)
        aims, positions = aims[keep], positions[keep]
    posterior = TeacherPosterior(6, 0.5, truncated=truncated)
    posterior.update([Observation(a, p) for a, p in zip(aims, positions, strict=True)])
    belief = posterior.belief()
    assert belief.bias_mean == pytest.approx(bias, abs=3 * belief.bias_sd + 0.05)
    assert belief.spread_mean == pytest.approx(spread, abs=0.1)
    assert belief.bias_sd < 0.15


def test_truncated_likelihood_stays_finite_far_in_the_tail() -> None:
    posterior = TeacherPosterior(6, 0.5, truncated=True)
    posterior.update([Observation(0.5, 1.2), Observation(2.5, 3.1), Observation(4.5, 4.9)])
    belief = posterior.belief()
    assert 0.2 < belief.bias_mean < 0.9


def test_predictive_with_a_certain_teacher_is_their_response() -> None:
    posterior = TeacherPosterior(6, 0.5, truncated=True)
    # Many exact observations pin the posterior to bias 0.5, spread near the grid's 0.5.
    rng = np.random.default_rng(0)
    aims = rng.uniform(1, 5, 400)
    posterior.update([Observation(a, a + 0.5 + 0.5 * rng.standard_normal()) for a in aims])
    aims_now = np.array([0.5, 2.0, 4.5])
    np.testing.assert_allclose(
        posterior.predictive(aims_now),
        response_probabilities(aims_now, 0.5, 6, bias=0.5),
        atol=0.03,
    )


def test_induction_from_counts_matches_the_full_solve_at_a_state() -> None:
    policy = solve(PAPER, "deviation")
    counts = np.array([2, 1, 0, 3, 0, 1])
    plan = backward_induction(PAPER.target - counts, PAPER.transitions, PAPER.horizon, "deviation")
    assert int(plan.actions[0][0]) == policy.action(counts)


def test_oracle_with_centre_aims_equals_the_exact_planner() -> None:
    oracle = OraclePlanner(PAPER, 0.0, 0.5, aims=np.arange(6) + 0.5)
    assert oracle.plan.expected_deviation == pytest.approx(0.073983, abs=5e-7)
    np.testing.assert_allclose(oracle.responses, transition_matrix(6, 0.5))


def test_continuous_aiming_can_only_help_the_oracle() -> None:
    centres = OraclePlanner(PAPER, 0.6, 0.5, aims=np.arange(6) + 0.5).plan.expected_deviation
    grid = OraclePlanner(PAPER, 0.6, 0.5).plan.expected_deviation
    assert grid <= centres


def test_adaptive_decision_carries_its_belief_and_expectation() -> None:
    planner = AdaptivePlanner(PAPER)
    history = [Observation(2.5, 3.2), Observation(0.5, 1.1)]
    decision = planner.decide(np.array([0, 1, 0, 1, 0, 0]), history)
    assert isinstance(decision, PlannerDecision)
    assert decision.belief is not None and decision.belief["observations"] == 2
    assert decision.belief["bias_mean"] > 0.2
    assert decision.expected_deviation is not None and 0 <= decision.expected_deviation < 1
    assert planner.aims[0] <= decision.aim <= planner.aims[-1]
    with pytest.raises(ValueError):
        planner.decide(np.full(6, 2), history)


def test_decide_wraps_the_paper_planners_at_interval_centres() -> None:
    exact = ExactPlanner(solve(PAPER, "deviation"))
    decision = decide(exact, np.zeros(6, dtype=np.int64), [])
    assert decision is not None and decision.aim == decision.interval + 0.5


def test_adaptive_beats_the_fixed_model_on_biased_teachers() -> None:
    exact = ExactPlanner(solve(PAPER, "deviation"))
    adaptive = AdaptivePlanner(PAPER)
    rng = np.random.default_rng(11)
    teachers = [SimulatedTeacher(float(b), 0.5) for b in rng.choice([-0.8, 0.8], 12)]
    fixed, learnt = [], []
    for teacher in teachers:
        for planner, sink in ((exact, fixed), (adaptive, learnt)):
            positions = collect_active(planner, PAPER, rng, teacher)
            counts = np.bincount(np.minimum(positions.astype(int), 5), minlength=6)
            sink.append(np.abs(counts - 2).sum() / 24)
    assert np.mean(learnt) < 0.75 * np.mean(fixed)
