"""The method's commands on a grid of two features: ``--grid N1xN2`` instead of ``--bins N``."""

import json
from pathlib import Path

import pytest
from typer.testing import CliRunner

from demoshape.cli import app
from demoshape.planning.exact import SolvedPolicy
from demoshape.planning.ppo import PPOModel

runner = CliRunner()


def run(*args: str) -> tuple[int, str, str]:
    result = runner.invoke(app, list(args))
    return result.exit_code, result.stdout, result.stderr


def solved(*args: str) -> dict:
    code, stdout, stderr = run("solve", *args, "--json")
    assert code == 0, stderr
    return json.loads(stdout)


def test_solve_on_a_grid_prints_the_one_dimensional_keys_and_writes_a_grid_policy(
    tmp_path: Path,
) -> None:
    out = tmp_path / "grid.npz"
    grid = solved("--grid", "2x3", "--sigma", "0.5,0.8", "--out", str(out))
    line = solved("--bins", "6")
    assert grid.keys() == line.keys() | {"checksum", "file"}
    assert grid["problem"]["grid"] == [2, 3]
    assert grid["problem"]["sigmas"] == [0.5, 0.8]
    assert grid["problem"]["target_counts"] == [2] * 6
    policy = SolvedPolicy.load(out)
    assert policy.problem.grid == (2, 3) and policy.checksum() == grid["checksum"]


def test_a_one_by_n_grid_agrees_with_the_one_dimensional_solve() -> None:
    counts = ("--target-counts", "2,1,3,2,2", "--sigma", "0.6")
    grid = solved("--grid", "1x5", *counts)
    line = solved("--bins", "5", *counts)
    assert grid["expected_deviation"] == line["expected_deviation"]
    assert grid["expected_return"] == line["expected_return"]
    assert grid["states"] == line["states"]


def test_a_grid_target_is_the_product_of_the_axes_kinds() -> None:
    both = solved("--grid", "3x3", "--horizon", "9", "--target", "normal")
    mixed = solved("--grid", "3x2", "--horizon", "12", "--target", "normal,uniform")
    # Quotas 9 x outer((0.157, 0.685, 0.157)): corners 0.223, edges 0.969, centre 4.217. The five
    # left over go to the four edges and to corner 0: its 0.223 beats the centre's 0.217 and
    # ties the other corners, the lower cell winning.
    assert both["problem"]["target_counts"] == [1, 1, 0, 1, 4, 1, 0, 1, 0]
    assert mixed["problem"]["target_counts"] == [1, 1, 4, 4, 1, 1]


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["solve", "--grid", "3"], "--grid must be N1xN2"),
        (["solve", "--grid", "3x0"], "--grid must be N1xN2"),
        (["solve", "--grid", "axb"], "--grid must be N1xN2"),
        (["solve", "--grid", "3x3", "--bins", "9"], "either --bins or --grid"),
        (["train-ppo", "--out", "x.npz", "--grid", "2x2", "--bins", "4"], "either --bins"),
        (["simulate", "--grid", "2x2", "--bins", "4"], "either --bins or --grid"),
        (["solve", "--grid", "2x2", "--sigma", "0.5,0.5,0.5"], "--sigma takes one"),
        (["solve", "--bins", "4", "--sigma", "0.5,0.5"], "--sigma takes one"),
        (["solve", "--grid", "2x2", "--sigma", "0.5,-1"], "--sigma must be positive"),
        (["solve", "--grid", "2x2", "--target-counts", "1,1,1"], "expected 4"),
        (["solve", "--grid", "2x2", "--target", "normal,zipf"], "unknown target"),
        (["solve", "--grid", "2x2", "--target", "a,b,c"], "--target takes one"),
        (["simulate", "--grid", "2x2", "--planner", "adaptive"], "one feature"),
        (["simulate", "--grid", "2x2", "--plot", "x.png"], "do not apply with --grid"),
        (["simulate", "--grid", "2x2", "--target", "normal"], "with --planner only"),
    ],
)
def test_a_bad_grid_argument_exits_2_with_one_line(args: list[str], message: str) -> None:
    code, stdout, stderr = run(*args)
    assert code == 2
    assert message in stderr
    assert len(stderr.strip().splitlines()) == 1
    assert stdout == ""


def test_simulate_on_a_grid_compares_natural_exact_and_greedy(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setenv("DEMOSHAPE_DATA_DIR", str(tmp_path))
    code, stdout, stderr = run("simulate", "--grid", "2x2", "--trials", "8", "--json")
    assert code == 0, stderr
    report = json.loads(stdout)
    assert report["targets"].keys() == {"uniform", "normal", "bimodal"}
    for row in report["targets"].values():
        assert {"natural", "exact", "greedy", "natural_vs_exact", "greedy_vs_exact"} <= row.keys()
        assert row["exact"]["n"] == 8
        assert row["exact"]["mean"] < row["natural"]["mean"]
    code, stdout, _ = run("simulate", "--grid", "2x2", "--trials", "4")
    assert code == 0 and "2 x 2 grid" in stdout and "bimodal" in stdout


def test_train_ppo_on_a_grid_and_simulate_with_its_model(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setenv("DEMOSHAPE_DATA_DIR", str(tmp_path))
    out = tmp_path / "grid-ppo.npz"
    code, stdout, stderr = run(
        "train-ppo", "--out", str(out), "--grid", "2x2", "--horizon", "4", "--episodes", "128",
        "--json",
    )  # fmt: skip
    assert code == 0, stderr
    assert json.loads(stdout)["problem"]["grid"] == [2, 2]
    assert PPOModel.load(out).problem.grid == (2, 2)
    code, stdout, stderr = run(
        "simulate", "--grid", "2x2", "--horizon", "4", "--planner", f"ppo:{out}", "--trials",
        "3", "--json",
    )  # fmt: skip
    assert code == 0, stderr
    assert len(json.loads(stdout)["per_trial"]) == 3
    code, _, stderr = run("simulate", "--bins", "4", "--horizon", "4", "--planner", f"ppo:{out}")
    assert code == 2 and "trained for" in stderr
