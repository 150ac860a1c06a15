"""``demoshape experiment bc``, reduced: one seed, a few teachers, a few epochs, end to end."""

import json
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from demoshape.cli import app
from support.shared_data import PAPER_DATA, needs_shared

runner = CliRunner()
REDUCED = ("experiment", "bc", "--seeds", "1", "--teachers", "3", "--epochs", "3")


def run(*args: str) -> tuple[int, str, str]:
    result = runner.invoke(app, list(args))
    return result.exit_code, result.stdout, result.stderr


@pytest.mark.parametrize(
    ("task", "paper_row"),
    [
        ("forward", "| unseen | paper (real robot) | 0.319 (0.169) | 0.216 (0.103) |"),
        ("backward", "| unseen | paper (real robot) | 1.131 (0.145) | 0.778 (0.111) |"),
    ],
)
def test_the_reduced_experiment_reports_the_table_the_report_and_the_figure(
    tmp_path: Path, task: str, paper_row: str
) -> None:
    report_dir, figure_path = tmp_path / "report", tmp_path / "figure.png"
    code, stdout, _ = run(
        *REDUCED, "--task", task, "--json", "--report", str(report_dir), "--plot", str(figure_path)
    )
    assert code == 0
    result = json.loads(stdout)
    assert (result["task"], result["seeds"], result["teachers"]) == (task, [0], 3)
    (seed,) = result["per_seed"]
    # Every teacher finished both blocks through the session code: 12 valid throws each.
    assert seed["demonstrations"] == {"natural": 36, "active": 36}
    # The study's planner balanced the active blocks (eq. 6: lower is closer to uniform).
    assert seed["e_dev"]["active"] < seed["e_dev"]["natural"]
    for name, targets in (("overall", 18), ("unseen", 19)):
        row = seed["test_sets"][name]
        assert row["natural"]["n"] == row["active"]["n"] == targets
        assert row["df"] == targets - 1
        assert row["difference"] == pytest.approx(row["natural_mean"] - row["active_mean"])
        assert 0 <= row["p"] <= 1
        spread = result["over_seeds"][name]
        assert spread["seeds"] == 1
        assert spread["d_z"]["mean"] == pytest.approx(row["d_z"])
        assert spread["d_z"]["sd"] is None
    report = (report_dir / "report.md").read_text()
    assert paper_row in report
    assert "| overall | 0 |" in report
    for figure in (report_dir / "e_dist.png", figure_path):
        assert figure.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (("--task", "sideways"), "not calibrated for task 'sideways'"),
        (("--seeds", "0"), "--seeds must be at least 1"),
        (("--teachers", "1"), "--teachers must be at least 2"),
        (("--epochs", "0"), "--epochs must be at least 1"),
        (("--workers", "3"), "--workers must be 1 or 2"),
        (("--paper-data", "/nonexistent"), "--paper-data: /nonexistent/forward: not a directory"),
    ],
)
def test_bad_arguments_exit_2_with_one_line(args: tuple[str, ...], message: str) -> None:
    code, stdout, stderr = run("experiment", "bc", *args, "--json")
    assert code == 2
    assert stdout == ""
    assert message in stderr
    assert len(stderr.strip().splitlines()) == 1


@needs_shared
def test_the_teachers_can_be_fitted_to_the_papers_data_given() -> None:
    code, stdout, _ = run(*REDUCED, "--teachers", "2", "--paper-data", str(PAPER_DATA), "--json")
    assert code == 0
    population = json.loads(stdout)["population"]
    assert population["participants"] == 17
    assert population["preferred_mean_m"] == pytest.approx(1.0026, abs=1e-4)


def test_two_workers_train_the_same_policies_as_one(tmp_path: Path) -> None:
    from demoshape.experiments.bc_experiment import collect, experiment_protocol, train_conditions
    from demoshape.learning.bc import BCConfig
    from demoshape.services.context import context_at
    from demoshape.sim.population import PAPER_POPULATIONS
    from demoshape.store.migrate import upgrade

    url = f"sqlite:///{tmp_path / 'study.db'}"
    upgrade(url)
    context = context_at(url, tmp_path, password_cost="minimal")
    try:
        traits = PAPER_POPULATIONS["forward"].draw(2, np.random.default_rng(0))
        records = collect(context, experiment_protocol("forward"), traits, seed=0)
    finally:
        context.dispose()
    config = BCConfig(epochs=2)
    one, two = train_conditions(records, config, 1), train_conditions(records, config, 2)
    assert set(one) == set(two) == {"natural", "active"}
    for condition in one:
        assert one[condition].metadata.losses == two[condition].metadata.losses
        assert one[condition].metadata.participants == (1, 2)
