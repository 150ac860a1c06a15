"""replay-paper-data: the recorded throws replayed in the simulator, as pure JSON."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from demoshape.sim.tasks import calibration
from support.cli_runner import run
from support.shared_data import PAPER_DATA, needs_shared


@needs_shared
@pytest.mark.parametrize("task", ["forward", "backward"])
def test_replays_the_main_participants_throws_of_a_task(task: str) -> None:
    code, out, err = run("replay-paper-data", str(PAPER_DATA), "--task", task, "--json")
    assert code == 0, err
    report = json.loads(out)
    recorded = calibration(task).in_sample
    assert report["throws"] == 408 and report["participants"] == 17
    assert report["negative"] == recorded.negative
    assert report["correlation"] == pytest.approx(recorded.correlation, abs=2e-3)
    assert report["mae_m"] == pytest.approx(recorded.mae_m, abs=2e-3)
    assert report["measured_mean_m"] == pytest.approx(recorded.measured_mean_m, abs=1e-3)
    assert report["calibration"]["direction"] == (1 if task == "forward" else -1)
    assert "cross_validated" not in report


@needs_shared
def test_the_task_folder_itself_is_accepted_and_the_text_names_the_figures() -> None:
    code, out, err = run("replay-paper-data", str(PAPER_DATA / "backward"), "--task", "backward")
    assert code == 0, err
    assert out.startswith("backward: 408 throws of 17 participants; measured mean 0.901 m")
    assert "released along -1 x" in out


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--task", "sideways"], "error: --task must be 'forward' or 'backward'"),
        ([], "error: "),
    ],
)
def test_bad_arguments_exit_2_on_one_line(tmp_path: Path, args: list[str], message: str) -> None:
    code, out, err = run("replay-paper-data", str(tmp_path / "missing"), *args)
    assert code == 2
    assert out == ""
    assert err.startswith(message) and len(err.strip().splitlines()) == 1
