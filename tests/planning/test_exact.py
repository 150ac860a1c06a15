"""The exact solver against an independent brute force: plain recursion over the tree."""

import contextlib
import functools
import itertools
import json
import threading
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest

from demoshape.core.reward import deviation, reward
from demoshape.planning import cache
from demoshape.planning.cache import load_or_solve, policy_path
from demoshape.planning.exact import ExactPlanner, Objective, SolvedPolicy, solve
from demoshape.planning.files import file_lock
from demoshape.planning.problem import CollectionProblem


def brute_force(problem: CollectionProblem, objective: Objective) -> float:
    """Expectimax over the whole tree of histories, with no state sharing."""
    p, target, horizon = problem.transitions, problem.target, problem.horizon
    n = problem.n_bins

    def value(counts: tuple[int, ...]) -> float:
        k = sum(counts)
        if k == horizon:
            return float(deviation(counts, target)) if objective is Objective.DEVIATION else 0.0
        options = []
        for a in range(n):
            total = 0.0
            for j in range(n):
                nxt = list(counts)
                nxt[j] += 1
                later = value(tuple(nxt))
                if objective is Objective.PAPER:
                    later += float(reward(nxt, target, k + 1))
                total += p[a, j] * later
            options.append(total)
        return min(options) if objective is Objective.DEVIATION else max(options)

    return value((0,) * n)


def evaluate(policy: SolvedPolicy) -> tuple[float, float]:
    """Expected e_dev and eq. 5 return of a policy, by memoised recursion over states."""
    problem = policy.problem
    p, target, horizon = problem.transitions, problem.target, problem.horizon

    @functools.cache
    def value(counts: tuple[int, ...]) -> tuple[float, float]:
        if sum(counts) == horizon:
            return float(deviation(counts, target)), 0.0
        a = policy.action(np.array(counts))
        dev = ret = 0.0
        for j in range(problem.n_bins):
            nxt = list(counts)
            nxt[j] += 1
            d, r = value(tuple(nxt))
            dev += p[a, j] * d
            ret += p[a, j] * (r + float(reward(nxt, target, sum(nxt))))
        return dev, ret

    return value((0,) * problem.n_bins)


CASES = [
    ((1, 1), 0.5),
    ((2, 1), 0.8),
    ((1, 1, 1), 0.3),
    ((2, 0, 1), 1.0),
    ((1, 2, 1), 0.5),
    ((1, 1, 1, 1), 0.7),
]


@pytest.mark.parametrize("objective", list(Objective))
@pytest.mark.parametrize(("target", "sigma"), CASES)
def test_optimal_value_matches_brute_force(
    target: tuple[int, ...], sigma: float, objective: Objective
) -> None:
    problem = CollectionProblem(target, sigma)
    policy = solve(problem, objective)
    expected = brute_force(problem, objective)
    solved = (
        policy.expected_deviation if objective is Objective.DEVIATION else policy.expected_return
    )
    assert solved == pytest.approx(expected, abs=1e-12)


@pytest.mark.parametrize("objective", list(Objective))
@pytest.mark.parametrize(("target", "sigma"), CASES)
def test_both_reported_values_belong_to_the_solved_policy(
    target: tuple[int, ...], sigma: float, objective: Objective
) -> None:
    policy = solve(CollectionProblem(target, sigma), objective)
    dev, ret = evaluate(policy)
    assert policy.expected_deviation == pytest.approx(dev, abs=1e-12)
    assert policy.expected_return == pytest.approx(ret, abs=1e-12)


def test_no_deterministic_policy_beats_the_solver_on_a_tiny_case() -> None:
    problem = CollectionProblem((2, 1), 0.6)
    best = solve(problem, Objective.DEVIATION)
    states = [(a, b) for a in range(4) for b in range(4) if a + b < 3]
    values = []
    for choice in itertools.product(range(2), repeat=len(states)):
        table = dict(zip(states, choice, strict=True))
        candidate = SolvedPolicy(
            problem=problem,
            objective=Objective.DEVIATION,
            actions=tuple(
                np.array(
                    [
                        table[tuple(int(x) for x in c)]
                        for c in best.index.unrank(k, np.arange(best.index.layer_size(k)))
                    ]
                )
                for k in range(3)
            ),
            expected_deviation=0.0,
            expected_return=0.0,
            seconds=0.0,
            index=best.index,
        )
        values.append(evaluate(candidate)[0])
    assert min(values) == pytest.approx(best.expected_deviation, abs=1e-12)


def test_known_value_of_the_paper_setting() -> None:
    policy = solve(CollectionProblem((2,) * 6, 0.5), Objective.DEVIATION)
    assert policy.expected_deviation == pytest.approx(0.073983, abs=5e-7)
    assert policy.states == 18564


def test_policy_round_trips_through_a_file(tmp_path: Path) -> None:
    policy = solve(CollectionProblem((2, 2, 2), 0.5), Objective.PAPER)
    path = tmp_path / "policy.npz"
    checksum = policy.save(path)
    planner = ExactPlanner.from_file(path)
    assert planner.checksum == checksum == policy.checksum()
    assert planner.policy.expected_return == policy.expected_return
    for counts in ([0, 0, 0], [2, 1, 0], [0, 3, 2]):
        assert planner.next_interval(np.array(counts)) == policy.action(np.array(counts))


def test_damaged_policy_file_is_rejected(tmp_path: Path) -> None:
    policy = solve(CollectionProblem((2, 2, 2), 0.5), Objective.DEVIATION)
    path = tmp_path / "policy.npz"
    policy.save(path)
    data = dict(np.load(path))
    data["actions"] = data["actions"].copy()
    data["actions"][3] ^= 0x11
    np.savez(path, **data)
    with pytest.raises(ValueError, match="checksum"):
        SolvedPolicy.load(path)
    path.write_bytes(b"not a policy")
    with pytest.raises(ValueError, match="not an exact policy"):
        SolvedPolicy.load(path)


def test_a_file_of_the_first_format_is_refused_and_the_cache_rebuilds_it(tmp_path: Path) -> None:
    problem = CollectionProblem((2, 2, 2), 0.5)
    policy = solve(problem, Objective.DEVIATION)
    path = policy_path(tmp_path, problem, Objective.DEVIATION)
    meta = policy.metadata() | {"format": "demoshape-exact-policy/1"}
    layers = {f"layer_{k:04d}": layer for k, layer in enumerate(policy.actions)}
    np.savez_compressed(path, meta=np.array(json.dumps(meta)), **layers)  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="format 'demoshape-exact-policy/1'"):
        SolvedPolicy.load(path)
    rebuilt = load_or_solve(problem, Objective.DEVIATION, tmp_path)
    assert rebuilt.checksum() == policy.checksum()
    assert SolvedPolicy.load(path).checksum() == policy.checksum()


def test_a_solve_of_the_same_file_elsewhere_is_waited_for_not_repeated(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    problem = CollectionProblem((2,) * 3, 0.5)
    path = policy_path(tmp_path, problem, Objective.DEVIATION)
    waiting = threading.Event()
    real_lock = cache.file_lock

    @contextlib.contextmanager
    def signalled(locked: Path) -> Iterator[None]:
        waiting.set()  # found no file, about to wait for the lock
        with real_lock(locked):
            yield

    monkeypatch.setattr(cache, "file_lock", signalled)
    loaded: list[SolvedPolicy] = []
    with file_lock(path):  # another process solving the same file
        waiter = threading.Thread(
            target=lambda: loaded.append(load_or_solve(problem, Objective.DEVIATION, tmp_path))
        )
        waiter.start()
        assert waiting.wait(30)
        written = solve(problem, Objective.DEVIATION)
        written.save(path)
        monkeypatch.setattr(cache, "solve", lambda *_: pytest.fail("solved a second time"))
    waiter.join(30)
    assert [p.checksum() for p in loaded] == [written.checksum()]


def test_checksums_are_those_protocols_recorded_before_the_second_format() -> None:
    uniform = solve(CollectionProblem((2,) * 6, 0.5), Objective.DEVIATION)
    grid = solve(CollectionProblem((1,) * 9, 0.5, (3, 3)), Objective.PAPER)
    assert uniform.checksum() == "0d3a721b9c81856f95dfc75bf96f1cb0d7d39f56528df019814ef01811f7098d"
    assert grid.checksum() == "28a1802cff835c74eb685ebb581b1e3bf072703b6b4af174c258e156b04ced4c"


@pytest.mark.parametrize("n_bins", [1, 3, 16, 17])
def test_every_action_survives_the_file(tmp_path: Path, n_bins: int) -> None:
    counts = (3,) * n_bins if n_bins <= 3 else (1, 2) + (0,) * (n_bins - 3) + (1,)
    problem = CollectionProblem(counts, 0.4)
    policy = solve(problem, Objective.PAPER)
    policy.save(tmp_path / "p.npz")
    loaded = SolvedPolicy.load(tmp_path / "p.npz")
    for mine, theirs in zip(policy.actions, loaded.actions, strict=True):
        np.testing.assert_array_equal(mine, theirs)


@pytest.mark.parametrize("counts", [[0, 0], [1, 1, 1, 1], [-1, 0, 0], [3, 2, 1]])
def test_queries_outside_the_state_space_are_rejected(counts: list[int]) -> None:
    policy = solve(CollectionProblem((2, 2, 2), 0.5), Objective.DEVIATION)
    with pytest.raises(ValueError):
        policy.action(np.array(counts))


def test_optimal_policy_asks_for_the_missing_interval_when_the_teacher_is_precise() -> None:
    policy = solve(CollectionProblem((1, 1, 1, 1), 0.05), Objective.DEVIATION)
    assert policy.expected_deviation < 1e-6
    assert policy.action(np.array([1, 1, 0, 1])) == 2
