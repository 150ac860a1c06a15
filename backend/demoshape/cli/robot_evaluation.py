"""``evaluate-bc --robot``: the paper's BC evaluation walked through at the terminal.

Prompts go to stderr and answers come from stdin, so ``--json`` leaves stdout to the result
alone. Ctrl-C, a closed terminal (SIGHUP, or the end of stdin) and SIGTERM stop the evaluation
the same way: what was typed is stored, the arm is restored, one line says how to resume, and
the exit code is 130. A robot that cannot be reached, or is lost, is one line and exit code 2.
"""

from __future__ import annotations

import json
import math
import re
import secrets
import signal
import sys
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import IO, TYPE_CHECKING, Any

import typer

from demoshape.cli.shared import UsageError, emit, study_errors, usage_errors
from demoshape.experiments.robot_evaluation_runs import EvaluationRun, TargetSet
from demoshape.learning.robot_trials import checked_targets, paper_targets
from demoshape.services.context import ServiceContext

if TYPE_CHECKING:  # importing the adapter loads qi, which only a robot run needs
    from demoshape.robot.naoqi import NaoqiRobot

LANDING_RANGE_M = (-1.0, 6.0)
"""What a typed landing may be (m along the task's direction; negative: behind the robot)."""
SKIP = "skip"
INTERRUPTED_EXIT = 130
_SEPARATORS = re.compile(r"[\s,;]+")


def read_targets(spec: str) -> TargetSet:
    """``overall`` or ``unseen`` (the paper's test sets), else a file of target distances (m):
    a JSON list, or numbers separated by spaces, commas or new lines (``#`` starts a comment)."""
    if spec in ("overall", "unseen"):
        return TargetSet(spec, paper_targets(spec))
    path = Path(spec)
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise UsageError(
            f"--targets is overall, unseen or a file of distances; cannot read {spec}: {exc}"
        ) from None
    try:
        if text.lstrip().startswith("["):
            listed = json.loads(text)
            if not isinstance(listed, list):
                raise ValueError("not a list")
            values = [float(v) for v in listed]
        else:
            lines = (line.split("#", 1)[0] for line in text.splitlines())
            values = [float(v) for line in lines for v in _SEPARATORS.split(line) if v]
    except (TypeError, ValueError) as exc:
        raise UsageError(f"{spec}: not a list of distances in metres ({exc})") from None
    return TargetSet(f"file {path.name}", checked_targets(values, spec))


def parse_landing(text: str) -> float | None:
    """A typed landing: metres within :data:`LANDING_RANGE_M`, or ``skip`` (None)."""
    answer = text.strip().lower()
    if answer == SKIP:
        return None
    try:
        value = float(answer.replace(",", "."))
    except ValueError:
        raise ValueError(f"{text.strip()!r} is not a distance in metres") from None
    low, high = LANDING_RANGE_M
    if not (math.isfinite(value) and low <= value <= high):
        raise ValueError(f"{value:g} m is outside [{low:g}, {high:g}] m")
    return value


class TerminalExperimenter:
    """Asks on ``prompts`` (stderr) and reads ``answers`` (stdin); the end of the answers is
    an interruption (:class:`EOFError`)."""

    def __init__(self, answers: IO[str], prompts: IO[str]) -> None:
        self._answers = answers
        self._prompts = prompts

    def _ask(self, prompt: str) -> str:
        self._prompts.write(prompt)
        self._prompts.flush()
        line = self._answers.readline()
        if not line:
            raise EOFError("the terminal closed")
        return line

    def ready(self, number: int, total: int, task: str) -> bool:
        """Enter throws trial ``number``; ``skip`` skips it."""
        while True:
            answer = self._ask(
                f"trial {number}/{total} ({task}): load the ball, Enter to throw or 'skip': "
            )
            if not answer.strip():
                return True
            if answer.strip().lower() == SKIP:
                return False
            self._prompts.write("  press Enter to throw, or type skip\n")

    def landing(self, number: int, total: int, task: str) -> float | None:
        """The landing typed for trial ``number``, asked again until it is valid."""
        while True:
            answer = self._ask(f"trial {number}/{total}: landing in m ({task}), or 'skip': ")
            try:
                return parse_landing(answer)
            except ValueError as exc:
                self._prompts.write(f"  {exc}; type the distance again\n")


@contextmanager
def stops_as_interrupts() -> Iterator[None]:
    """SIGTERM and SIGHUP (a closed terminal) raise KeyboardInterrupt, as Ctrl-C does."""
    numbers = (signal.SIGTERM, signal.SIGHUP)
    previous = {n: signal.signal(n, signal.default_int_handler) for n in numbers}
    try:
        yield
    finally:
        for number, handler in previous.items():
            signal.signal(number, handler)


def draw_seed(seed: int | None) -> int:
    """``seed``, or a fresh one when none was given (stored with the evaluation)."""
    if seed is None:
        return secrets.randbelow(2**31)
    if not 0 <= seed < 2**31:
        raise UsageError("--seed must be from 0 to 2147483647")
    return seed


def render(result: dict[str, Any]) -> str:
    """The paper's table of an evaluation, one line per task."""
    lines = [
        f"evaluation #{result['evaluation']} ({result['test_set']}, seed {result['seed']}): "
        f"{result['entered']} of {len(result['trials'])} trials entered"
    ]
    for task, row in result["tasks"].items():
        means = ", ".join(
            f"{c} e_dist {s['mean']:.3f} (SD {s['sd']:.3f})" for c, s in row["summaries"].items()
        )
        line = f"{task}: {means or 'no complete target'} over {len(row['targets'])} targets"
        comparison = row["comparison"]
        if comparison is not None and comparison["t"] is not None:
            line += (
                f"; paired t({comparison['df']:g}) = {comparison['t']:.2f}, "
                f"p = {comparison['p']:.3f}, d = {comparison['cohens_d']:.2f}"
            )
        if row["skipped"]:
            line += f"; {row['skipped']} skipped"
        lines.append(line)
    if result["clipped"]:
        lines.append(
            f"{result['clipped']} of {len(result['trials'])} policy trajectories went beyond "
            "a joint limit and were clipped to it before they were played"
        )
    return "\n".join(lines)


def stopped(reason: str, entered: int, total: int, evaluation_id: int) -> str:
    """The one line said when an evaluation stops before its end."""
    return (
        f"{reason}: {entered} of {total} trials are stored; the same command resumes "
        f"evaluation #{evaluation_id}"
    )


def finish(result: dict[str, Any], as_json: bool) -> None:
    """Print the result (the table, or JSON on stdout)."""
    emit(result, as_json, render)


def interrupted(result: dict[str, Any]) -> typer.Exit:
    """Say how far an interrupted evaluation got; the exit to raise."""
    line = stopped("interrupted", result["entered"], len(result["trials"]), result["evaluation"])
    typer.echo(line, err=True)
    return typer.Exit(code=INTERRUPTED_EXIT)


@contextmanager
def robot_errors() -> Iterator[None]:
    """A robot's error as a usage error: one line on stderr, exit code 2."""
    from demoshape.robot.adapter import RobotError

    try:
        yield
    except RobotError as exc:
        raise UsageError(str(exc)) from None


def _announce(run: EvaluationRun) -> None:
    done = len(run.trials) - len(run.pending)
    verb = "resuming" if run.resumed else "starting"
    typer.echo(
        f"{verb} evaluation #{run.id} of {run.study.name!r} on {run.target_set.name} "
        f"(seed {run.seed}): {done} of {len(run.trials)} trials entered",
        err=True,
    )


def _play_all(context: ServiceContext, run: EvaluationRun, robot: NaoqiRobot) -> dict[str, Any]:
    """Throw the pending trials; the result, or the exit that says how far it got."""
    from demoshape.experiments import robot_evaluation_runs as runs
    from demoshape.experiments.robot_evaluation_procedure import run_trials
    from demoshape.robot.adapter import RobotError

    try:
        with stops_as_interrupts():
            run_trials(context, run, robot, TerminalExperimenter(sys.stdin, sys.stderr))
    except (KeyboardInterrupt, EOFError):
        raise interrupted(runs.evaluation_result(context, run.id)) from None
    except RobotError as exc:
        result = runs.evaluation_result(context, run.id)
        reason = f"the robot at {robot.url}: {exc}"
        line = stopped(reason, result["entered"], len(result["trials"]), run.id)
        raise UsageError(line) from None
    return runs.evaluation_result(context, run.id)


def evaluate_on_robot(
    study: str,
    models: Path | None,
    robot_url: str,
    targets: str,
    seed: int | None,
    as_json: bool,
) -> None:
    """Open (or resume) the evaluation of the study's models on ``targets`` and walk the
    experimenter through its pending trials on the robot at ``robot_url``."""
    from demoshape.experiments import robot_evaluation_runs as runs
    from demoshape.robot.access import access_from_settings, robot_from_settings
    from demoshape.services.bc_files import default_models_dir
    from demoshape.services.context import open_context
    from demoshape.services.studies import study_by_reference
    from demoshape.settings import Settings

    with usage_errors(), study_errors(), robot_errors():
        target_set = read_targets(targets)
        chosen_seed = draw_seed(seed)
        settings = Settings()
        access = access_from_settings(settings)
        tcps = robot_url.strip().lower().startswith("tcps:")
        if tcps and access.credentials and access.credentials_for(robot_url) is None:
            raise UsageError(
                "--robot: the robot's password goes only to DEMOSHAPE_ROBOT_URL and the "
                "addresses of DEMOSHAPE_ROBOT_ALLOWED"
            )
        robot = robot_from_settings(settings, robot_url)
        if robot is None:
            raise UsageError("--robot is tcp://HOST:9559 (NAOqi 2.5) or tcps://HOST:9503 (2.9)")
        with open_context(settings) as context:
            info = study_by_reference(context, study)
            folder = models or default_models_dir(context.data_dir, info.id)
            robot.connect()
            try:
                hand = robot.arm_angles()[-1]
                run = runs.open_evaluation(
                    context, info, folder, target_set, chosen_seed, robot_url, hand
                )
                _announce(run)
                result = _play_all(context, run, robot)
            finally:
                robot.disconnect()
    finish(result, as_json)
