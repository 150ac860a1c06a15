"""``evaluate-bc --robot`` against the simulated Pepper over qi: the whole procedure, the
landings typed from where the simulator's ball landed, interrupted and resumed."""

from __future__ import annotations

import json
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest

from cli_runner import run
from demoshape.learning.robot_trials import played_throw, trial_order
from demoshape.services.bc_runs import load_models
from demoshape.sim.rollout import BallisticSimulator
from demoshape.sim.tasks import task_config
from robot.simulated import SimulatedRobot
from robot.terminal import EvaluationProcess, environment
from test_cli_study import synthetic

TARGETS = (0.5, 1.0, 1.5)
SEED = 7


@pytest.fixture
def study(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> str:
    """A synthetic forward study with BC models trained for 3 epochs."""
    for name, value in environment(tmp_path).items():
        monkeypatch.setenv(name, value)
    code, out, err = run("import-paper-data", str(synthetic(tmp_path / "paper")), "--json")
    assert code == 0, err
    name = str(json.loads(out)["study_name"])
    code, _, err = run("train-bc", "--study", name, "--epochs", "3", "--json")
    assert code == 0, err
    return name


@pytest.fixture
def fast_robot() -> Iterator[SimulatedRobot]:
    """A simulated Pepper whose clock runs 40 times faster than real time."""
    simulated = SimulatedRobot(speed=40.0)
    yield simulated
    simulated.close()


def simulated_landings(root: Path, name: str) -> dict[tuple[float, str], float]:
    """Where the simulator lands each policy's throw of each target, clipped as played."""
    policies = load_models(root / "data" / "bc" / "study-1", 1, name)
    with BallisticSimulator(task_config("forward")) as simulator:
        return {
            (x, c): simulator.landing_distance(played_throw(policies[("forward", c)], x, 0).joints)
            for x in TARGETS
            for c in ("active", "natural")
        }


def answer_throw(evaluation: EvaluationProcess, robot: SimulatedRobot) -> float:
    """Confirm the throw, then type where the simulator's ball landed."""
    assert "load the ball" in evaluation.prompt()
    evaluation.answer("")
    assert "landing in m (forward)" in evaluation.prompt()
    landing = float(robot.test.lastThrowLanding("forward"))
    evaluation.answer(f"{landing:.6f}")
    return landing


def test_the_evaluation_runs_on_the_robot_and_resumes_after_an_interruption(
    tmp_path: Path, study: str, fast_robot: SimulatedRobot
) -> None:
    targets = tmp_path / "targets.txt"
    targets.write_text("# three targets\n0.5\n1.0, 1.5\n")
    arguments = ["--study", study, "--robot", fast_robot.url, "--targets", str(targets)]
    env = environment(tmp_path)
    fast_robot.motion.setStiffnesses("RArm", 0.7)

    first = EvaluationProcess([*arguments, "--seed", str(SEED)], env)
    typed = [answer_throw(first, fast_robot)]
    assert "load the ball" in first.prompt()
    first.answer("")
    assert "landing" in first.prompt()
    first.answer("far")  # not a number: asked again
    assert "landing" in first.prompt()
    first.answer("9")  # beyond the sane range: asked again
    assert "landing" in first.prompt()
    typed.append(float(fast_robot.test.lastThrowLanding("forward")))
    first.answer(f"{typed[-1]:.6f}")
    assert "trial 3/6" in first.prompt()
    first.interrupt()
    code, out, err = first.finish()

    assert code == 130, err
    assert out == ""
    assert "'far' is not a distance in metres" in err and "9 m is outside" in err
    assert err.rstrip().endswith(
        "interrupted: 2 of 6 trials are stored; the same command resumes evaluation #1"
    )
    assert fast_robot.motion.getStiffnesses("RArm") == pytest.approx([0.7] * 6)
    assert fast_robot.session.service("ALRobotPosture").getPosture() == "StandInit"

    second = EvaluationProcess([*arguments, "--seed", "99", "--json"], env)
    assert "trial 3/6" in second.prompt()
    assert "resuming evaluation #1" in second.stderr and "(seed 7): 2 of 6" in second.stderr
    second.answer("skip")
    typed += [answer_throw(second, fast_robot) for _ in range(3)]
    code, out, err = second.finish()

    assert code == 0, err
    result = json.loads(out)
    assert result["complete"] and result["seed"] == SEED and result["entered"] == 6
    order = trial_order(["forward"], ["active", "natural"], TARGETS, SEED)
    trials = result["trials"]
    assert [(t["target_m"], t["condition"]) for t in trials] == [
        (p.target_m, p.condition) for p in order
    ]
    assert [t["outcome"] for t in trials] == ["measured"] * 2 + ["skipped"] + ["measured"] * 3
    measured = [t for t in trials if t["outcome"] == "measured"]
    assert [t["landing_m"] for t in measured] == pytest.approx(typed, abs=1e-6)
    expected = simulated_landings(tmp_path, study)
    for t in measured:  # the robot threw each trial's own trajectory, in the stored order
        assert t["landing_m"] == pytest.approx(expected[(t["target_m"], t["condition"])], abs=2e-3)

    table = result["tasks"]["forward"]
    skipped = trials[2]["target_m"]
    assert table["skipped"] == 1 and table["dropped_targets"] == [skipped]
    assert table["targets"] == [x for x in TARGETS if x != skipped]
    for condition in ("active", "natural"):
        errors = [
            abs(t["target_m"] - t["landing_m"])
            for t in measured
            if t["condition"] == condition and t["target_m"] != skipped
        ]
        summary = table["summaries"][condition]
        assert summary["mean"] == pytest.approx(np.mean(errors))
        assert summary["sd"] == pytest.approx(np.std(errors))
    assert table["comparison"]["df"] == 1
    assert fast_robot.motion.getStiffnesses("RArm") == pytest.approx([0.7] * 6)


def test_an_unreachable_robot_is_one_line_and_exit_code_2(study: str) -> None:
    code, out, err = run("evaluate-bc", "--study", study, "--robot", "tcp://127.0.0.1:1")
    assert code == 2
    assert out == ""
    assert err.startswith("error: cannot reach the robot at tcp://127.0.0.1:1")
    assert len(err.strip().splitlines()) == 1


def test_a_bad_targets_file_is_one_line_and_exit_code_2(tmp_path: Path, study: str) -> None:
    targets = tmp_path / "targets.txt"
    for content, message in (
        ("0.5\nfar\n", "not a list of distances in metres"),
        ("0.5\n9\n", "target 2 (9.0) is not a distance in [0.05, 5.0] m"),
        ("0.5\n", "give 2 to 200 targets, not 1"),
        ("[0.5, 0.5]", "a target appears twice"),
    ):
        targets.write_text(content)
        code, _, err = run(
            "evaluate-bc",
            "--study",
            study,
            "--robot",
            "tcp://127.0.0.1:1",
            "--targets",
            str(targets),
        )
        assert code == 2, content
        assert message in err and len(err.strip().splitlines()) == 1, err
