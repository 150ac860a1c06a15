"""The layered solver against the decisions of the block-by-block solver it replaced.

The digests are sha256 over every layer's actions (uint8, rank order) as the previous solver
(commit ea6d354, one block of one layer at a time) chose them, ties included; the values are
its expected e_dev. A changed tie rule, chunking or successor rank changes a digest.
"""

import hashlib

import numpy as np
import pytest

from demoshape.core.teacher import response_probabilities
from demoshape.planning import induction
from demoshape.planning.induction import Induction, backward_induction
from demoshape.planning.problem import CollectionProblem
from demoshape.planning.states import CountIndex, reused, reused_tables
from planning.reference_induction import successor_table

PREVIOUS = {
    ((2, 2, 2, 2, 2, 2), 0.5, "deviation"): (
        "dd41da34c9f3a2750a5f6a76a0c0fa4f70d883a5c4f073d9bc3770a8420477b9",
        0.07398268901786002,
    ),
    ((2, 2, 2, 2, 2, 2), 0.5, "paper"): (
        "92e350b4d9c59af6e6b922ce59f941f9143a170e269e919206362997a1db255c",
        0.07536996173005213,
    ),
    ((1, 2, 3, 2, 1, 1, 2, 0), 0.8, "deviation"): (
        "0383b0d35ef0b3b201ad46d0bbc7ad52eec20dfb05bd4f79c8eb7b0e54d6b449",
        0.18970981995789224,
    ),
    ((1, 2, 3, 2, 1, 1, 2, 0), 0.8, "paper"): (
        "3b0417aff095b3fd597b1c4272ec1a28b0b21202e6e219a6b224d8a7cf0d575c",
        0.19169099415883106,
    ),
    ((2, 2, 2, 2, 2, 2, 2, 2), 0.5, "deviation"): (
        "4e72ea61bcacf15ed42ddfe44f4e3bef499a0483420c3a8aac424398216840c7",
        0.07712857269831908,
    ),
    ((2, 2, 2, 2, 2, 2, 2, 2), 0.5, "paper"): (
        "eacf6fb94b9ea1132e3a177349df98333e59d7775bc5c77496e2552cfdb24414",
        0.07806656245526285,
    ),
    ((10, 10, 10), 0.3, "deviation"): (
        "51b2268c8d55f86ed377723b6b5d76917d868ea96eac2a1662fbb27d7cab7d59",
        0.003303631959887226,
    ),
    ((10, 10, 10), 0.3, "paper"): (
        "d4d24b8cbd477fd6e666deeff29abc167ae6fdff404289827606afba3e55d3ef",
        0.003304322384032157,
    ),
    ((5, 3), 0.5, "deviation"): (
        "45241fe3a66558ae013ee8a0271793297acc6ab907febebf2c0f1453736fc2e0",
        0.03133624527643783,
    ),
    ((3,), 0.5, "paper"): (
        "709e80c88487a2411e1ee4dfb9f22a861492d20c4765150c0c794abd70f8147c",
        0.0,
    ),
    ((0, 4, 1, 0, 2), 0.2, "deviation"): (
        "5e1f1ae5558f5f9c312c01d3beba7a651d3d04d2411b2c579d8f7266dd9481c1",
        0.007108615585613201,
    ),
}

# 81 aim points, a biased teacher, planning from counts already collected (the adaptive planner).
AIMED = {
    "deviation": (
        "527eadc295be1e3288e3149dc812b599f624a08a06d9aa417c1cd073dc4266b6",
        0.15013030818327727,
    ),
    "paper": (
        "c8269d8ebb3729b9c58b5be0993c4850c689e6e13644d9f07d30e74d1260c8a2",
        0.1532292146378524,
    ),
}


def digest(result: Induction) -> str:
    """sha256 over every layer's actions as bytes."""
    h = hashlib.sha256()
    for layer in result.actions:
        h.update(np.ascontiguousarray(layer, dtype=np.uint8).tobytes())
    return h.hexdigest()


@pytest.mark.parametrize(("target", "sigma", "objective"), list(PREVIOUS))
def test_decisions_are_those_of_the_previous_solver(
    target: tuple[int, ...], sigma: float, objective: str
) -> None:
    problem = CollectionProblem(target, sigma)
    result = backward_induction(problem.target, problem.transitions, problem.horizon, objective)
    expected_digest, expected_deviation = PREVIOUS[(target, sigma, objective)]
    assert digest(result) == expected_digest
    assert result.expected_deviation == pytest.approx(expected_deviation, rel=1e-12, abs=1e-15)


@pytest.mark.parametrize("objective", list(AIMED))
def test_aimed_decisions_from_collected_counts_are_those_of_the_previous_solver(
    objective: str,
) -> None:
    responses = response_probabilities(np.linspace(-1, 7, 81), 0.6, 6, bias=0.3)
    remaining = np.full(6, 2) - np.array([2, 1, 0, 3, 0, 1])
    result = backward_induction(remaining, responses, 12, objective)
    expected_digest, expected_deviation = AIMED[objective]
    assert digest(result) == expected_digest
    assert result.expected_deviation == pytest.approx(expected_deviation, rel=1e-12)


def test_a_grid_problem_keeps_its_decisions() -> None:
    grid = CollectionProblem((1,) * 9, 0.5, (3, 3))
    result = backward_induction(grid.target, grid.transitions, grid.horizon, "deviation")
    assert digest(result) == "1d1076ab85a74b2ac276ceaefb7d144d83386ecf851e7a7b227243070efbd072"


def test_chunking_and_threads_do_not_change_the_policy(monkeypatch: pytest.MonkeyPatch) -> None:
    problem = CollectionProblem((2,) * 8, 0.5)
    expected, _ = PREVIOUS[((2,) * 8, 0.5, "paper")]
    monkeypatch.setattr(induction, "_CHUNK", 37)
    monkeypatch.setattr(induction, "_TASK", 37 * 5)
    for workers in (1, 2):
        args = (problem.target, problem.transitions, problem.horizon, "paper")
        assert digest(backward_induction(*args, workers=workers)) == expected


@pytest.mark.parametrize(("n_bins", "steps"), [(1, 3), (2, 5), (3, 6), (5, 4)])
def test_successor_table_holds_the_ranks_of_counts_plus_one(n_bins: int, steps: int) -> None:
    index = CountIndex(n_bins, steps)
    table = successor_table(n_bins, steps)
    assert table.shape == (n_bins - 1, index.layer_size(steps - 1))
    for k in range(steps):
        vectors = index.unrank(k, np.arange(index.layer_size(k)))
        successors = index.successor_ranks(vectors)
        np.testing.assert_array_equal(table[:, : index.layer_size(k)], successors[:, :-1].T)
        np.testing.assert_array_equal(successors[:, -1], np.arange(index.layer_size(k)))


def test_a_table_is_built_once_per_key_only_within_a_reuse_block() -> None:
    def table(size: int) -> object:
        return reused(("table", size), lambda: np.zeros(size))

    with reused_tables():
        first = table(5)
        assert table(5) is first
        assert table(6) is not first
    assert table(5) is not table(5)
