"""The command-line contract: JSON on stdout, one-line errors on stderr with exit code 2."""

import json
import subprocess
import sys
from pathlib import Path

import pytest

from support.cli_runner import run


def test_solve_reports_the_contract_fields_and_writes_a_loadable_policy(tmp_path: Path) -> None:
    out = tmp_path / "policy.npz"
    code, stdout, _ = run(
        "solve",
        "--bins",
        "6",
        "--horizon",
        "12",
        "--sigma",
        "0.5",
        "--target",
        "uniform",
        "--out",
        str(out),
        "--json",
    )
    assert code == 0
    result = json.loads(stdout)
    assert {"expected_deviation", "expected_return", "states", "seconds"} <= result.keys()
    assert result["expected_deviation"] == pytest.approx(0.073983, abs=5e-7)
    assert result["states"] == 18564
    from demoshape.planning.exact import SolvedPolicy

    assert SolvedPolicy.load(out).checksum() == result["checksum"]


def test_solve_with_paper_objective_and_custom_counts() -> None:
    code, stdout, _ = run(
        "solve",
        "--bins",
        "3",
        "--sigma",
        "0.4",
        "--target-counts",
        "2,1,1",
        "--objective",
        "paper",
        "--json",
    )
    assert code == 0
    result = json.loads(stdout)
    assert result["problem"]["horizon"] == 4
    assert result["expected_return"] <= 0


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["solve", "--bins", "0"], "--bins"),
        (["solve", "--sigma", "0"], "--sigma"),
        (["solve", "--sigma", "-1"], "--sigma"),
        (["solve", "--bins", "3", "--target-counts", "1,-2,1"], "negative"),
        (["solve", "--bins", "3", "--target-counts", "1,2"], "expected 3"),
        (["solve", "--bins", "2", "--target-counts", "1,x"], "whole numbers"),
        (["solve", "--bins", "2", "--target-counts", "1,1", "--horizon", "3"], "sum to 2"),
        (["solve", "--target", "zipf"], "unknown target"),
        (["solve", "--target", "uniform", "--target-counts", "1,1"], "either"),
        (["solve", "--objective", "fast"], "--objective"),
        (["simulate", "--planner", "nope"], "unknown planner"),
        (["simulate", "--trials", "0"], "--trials"),
        (["train-ppo", "--out", "x.zip", "--episodes", "0"], "--episodes"),
    ],
)
def test_bad_arguments_exit_2_with_one_line(args: list[str], message: str) -> None:
    code, stdout, stderr = run(*args)
    assert code == 2
    assert message in stderr
    assert len(stderr.strip().splitlines()) == 1
    assert stdout == ""


def test_simulate_one_planner_as_json(tmp_path: Path) -> None:
    code, stdout, _ = run(
        "simulate",
        "--planner",
        "greedy",
        "--bins",
        "4",
        "--trials",
        "5",
        "--seed",
        "3",
        "--json",
        "--plot",
        str(tmp_path / "greedy.png"),
    )
    assert code == 0
    result = json.loads(stdout)
    assert {"deviation_mean", "deviation_sd", "per_trial"} <= result.keys()
    assert len(result["per_trial"]) == 5
    assert (tmp_path / "greedy.png").stat().st_size > 0


def test_console_script_prints_no_traceback_on_a_type_error() -> None:
    script = Path(sys.executable).with_name("demoshape")
    done = subprocess.run(
        [str(script), "solve", "--sigma", "abc"], capture_output=True, text=True, check=False
    )
    assert done.returncode == 2
    assert "Traceback" not in done.stderr


def test_simulate_paper_table_renders_and_plots(tmp_path: Path) -> None:
    code, stdout, _ = run(
        "simulate", "--bins", "4", "--trials", "6", "--plot", str(tmp_path / "paper.png")
    )
    assert code == 0
    assert "uniform" in stdout and "Sensitivity" in stdout
    assert (tmp_path / "paper.png").stat().st_size > 0


def test_train_ppo_with_the_papers_settings(tmp_path: Path) -> None:
    from demoshape.planning.ppo import PPOModel

    out = tmp_path / "paper.npz"
    code, stdout, stderr = run(
        "train-ppo", "--out", str(out), "--bins", "3", "--horizon", "6", "--episodes", "100",
        "--paper-settings", "--json",
    )  # fmt: skip
    assert code == 0, stderr
    assert json.loads(stdout)["episodes"] == 100
    meta = PPOModel.load(out).metadata
    assert meta["settings"]["batch_size"] == 64 and meta["settings"]["n_envs"] == 128
    assert meta["episodes_trained"] == 128 and "selected" not in meta
