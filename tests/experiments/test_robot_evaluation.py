"""``evaluate-bc --robot`` against the simulated Pepper over qi: the whole procedure, the
landings typed from where the simulator's ball landed, interrupted and resumed."""

from __future__ import annotations

import json
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from demoshape.experiments.bc_training import load_models
from demoshape.learning.robot_trials import played_throw, trial_order
from demoshape.sim.tasks import task_config
from demoshape.sim.throw_simulator import BallisticSimulator
from support.cli_runner import run
from support.evaluation_terminal import EvaluationProcess, environment
from support.simulated_robot import SimulatedRobot
from support.synthetic_study import synthetic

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
def fast_robots() -> Iterator[Callable[[], SimulatedRobot]]:
    """Simulated Peppers whose clocks run 40 times faster than real time, made on demand."""
    made: list[SimulatedRobot] = []

    def make() -> SimulatedRobot:
        made.append(SimulatedRobot(speed=40.0))
        made[-1].motion.setStiffnesses("RArm", 0.7)
        return made[-1]

    yield make
    for simulated in made:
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


def assert_arm_restored(robot: SimulatedRobot) -> None:
    """The arm has the stiffness it had before the evaluation, in the rest posture."""
    assert robot.motion.getStiffnesses("RArm") == pytest.approx([0.7] * 6)
    assert robot.session.service("ALRobotPosture").getPosture() == "StandInit"


def test_the_evaluation_runs_on_the_robot_and_resumes_after_each_interruption(
    tmp_path: Path, study: str, fast_robots: Callable[[], SimulatedRobot]
) -> None:
    targets = tmp_path / "targets.txt"
    targets.write_text("# three targets\n0.5\n1.0, 1.5\n")
    arguments = ["--study", study, "--targets", str(targets)]
    env = environment(tmp_path)
    robot = fast_robots()

    # Ctrl-C at the third trial, after two typed landings (one typed wrong twice first).
    first = EvaluationProcess([*arguments, "--robot", robot.url, "--seed", str(SEED)], env)
    typed = [answer_throw(first, robot)]
    assert "load the ball" in first.prompt()
    first.answer("")
    for wrong in ("far", "9"):  # not a number, then beyond the sane range: asked again
        assert "landing" in first.prompt()
        first.answer(wrong)
    assert "landing" in first.prompt()
    typed.append(float(robot.test.lastThrowLanding("forward")))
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
    assert_arm_restored(robot)

    # Resumed (its own seed kept): a skip, a throw after the robot was pushed off its base
    # position, then the robot is lost.
    second = EvaluationProcess([*arguments, "--robot", robot.url, "--seed", "99"], env)
    assert "trial 3/6" in second.prompt()
    assert "resuming evaluation #1" in second.stderr and "(seed 7): 2 of 6" in second.stderr
    second.answer("skip")
    robot.motion.moveTo(0.3, 0.0, 0.0)
    typed.append(answer_throw(second, robot))
    assert robot.motion.getRobotPosition(True) == pytest.approx([0.0, 0.0, 0.0], abs=1e-6)
    assert "trial 5/6" in second.prompt()
    robot.kill()
    second.answer("")
    code, out, err = second.finish()
    assert code == 2, err
    lost = err.rstrip().rsplit("error: ", 1)[-1]  # not connected, or lost during the call
    assert lost.startswith(f"the robot at {robot.url}: ") and "\n" not in lost
    assert lost.endswith("4 of 6 trials are stored; the same command resumes evaluation #1")

    # Resumed on another robot, to the end.
    robot = fast_robots()
    third = EvaluationProcess([*arguments, "--robot", robot.url, "--json"], env)
    typed += [answer_throw(third, robot) for _ in range(2)]
    code, out, err = third.finish()
    assert code == 0, err
    assert_arm_restored(robot)
    check_result(json.loads(out), typed, simulated_landings(tmp_path, study))


def check_result(
    result: dict[str, Any], typed: list[float], expected: dict[tuple[float, str], float]
) -> None:
    """The stored order, the typed landings and the paper's table over them."""
    assert result["complete"] and result["seed"] == SEED and result["entered"] == 6
    order = trial_order(["forward"], ["active", "natural"], TARGETS, SEED)
    trials = result["trials"]
    assert [(t["target_m"], t["condition"]) for t in trials] == [
        (p.target_m, p.condition) for p in order
    ]
    assert [t["outcome"] for t in trials] == ["measured"] * 2 + ["skipped"] + ["measured"] * 3
    measured = [t for t in trials if t["outcome"] == "measured"]
    assert [t["landing_m"] for t in measured] == pytest.approx(typed, abs=1e-6)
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
    code, _, err = run("evaluate-bc", "--study", study, "--targets", "overall")
    assert code == 2
    assert err.strip() == (
        "error: --targets and --seed go with --robot (the simulator runs both sets)"
    )


def test_the_robots_password_goes_to_no_address_the_lab_did_not_configure(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    for name, value in environment(tmp_path).items():
        monkeypatch.setenv(name, value)
    monkeypatch.setenv("DEMOSHAPE_ROBOT_USER", "nao")
    monkeypatch.setenv("DEMOSHAPE_ROBOT_PASSWORD", "s3cret-pw")
    monkeypatch.setenv("DEMOSHAPE_ROBOT_URL", "tcps://pepper-1:9503")
    code, out, err = run("evaluate-bc", "--study", "any", "--robot", "tcps://127.0.0.1:1")
    assert (code, out) == (2, "")
    assert err.strip() == (
        "error: --robot: the robot's password goes only to DEMOSHAPE_ROBOT_URL and the "
        "addresses of DEMOSHAPE_ROBOT_ALLOWED"
    )
