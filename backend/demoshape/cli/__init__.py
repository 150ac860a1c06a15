"""The ``demoshape`` command line: thin wrappers over planning, study and analysis.

Every command validates its arguments up front; a bad argument prints one line to stderr and
exits with code 2. ``--json`` prints machine-readable results on stdout. The commands live in
one module per area (:mod:`.method`, :mod:`.server`, :mod:`.accounts`, :mod:`.study`,
:mod:`.learning`, :mod:`.robot`, :mod:`.experiment`) and are
registered here, in the order ``demoshape --help`` lists them, with their docstrings as help
texts less the reST markup (:func:`.shared.plain_help`). Each command imports what it
wraps inside its body, so that ``--help`` answers without loading the planners, torch, the
store or the web stack; the price is that a broken dependency shows only when a command that
needs it runs.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import typer

from demoshape.cli.accounts import (
    token_create,
    token_list,
    token_revoke,
    user_add,
    user_list,
    user_passwd,
    user_remove,
)
from demoshape.cli.erasure import participant_erase, participant_scrub
from demoshape.cli.experiment import experiment_bc
from demoshape.cli.learning import evaluate_bc, replay_paper_data, train_bc
from demoshape.cli.method import simulate, solve, train_ppo
from demoshape.cli.robot import robot_simulate
from demoshape.cli.server import backup, restore, serve
from demoshape.cli.shared import plain_help
from demoshape.cli.study import analyze, import_paper_data, simulate_study

app = typer.Typer(
    name="demoshape",
    help="Active demonstration collection: solve, train, simulate and run studies.",
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
)


@app.callback()
def _root() -> None:
    """Active demonstration collection: solve, train, simulate and run studies."""


def main() -> None:
    """Entry point of the console script."""
    app()


def _register(group: typer.Typer, command: Callable[..., Any], name: str | None = None) -> None:
    group.command(name, help=plain_help(command.__doc__))(command)


token_app = typer.Typer(help="API tokens for scripts (Authorization: Bearer <token>).")
_register(token_app, token_create, "create")
_register(token_app, token_list, "list")
_register(token_app, token_revoke, "revoke")
user_app = typer.Typer(help="Accounts: admins and experimenters.")
_register(user_app, user_add, "add")
_register(user_app, user_list, "list")
_register(user_app, user_passwd, "passwd")
_register(user_app, user_remove, "remove")
robot_app = typer.Typer(help="The robot: a simulated Pepper served over qi.")
_register(robot_app, robot_simulate, "simulate")
participant_app = typer.Typer(help="A participant's data: erasure on their request.")
_register(participant_app, participant_erase, "erase")
_register(participant_app, participant_scrub, "scrub")
experiment_app = typer.Typer(help="Experiments in simulation, where the truth is known.")
_register(experiment_app, experiment_bc, "bc")

_register(app, solve)
_register(app, simulate)
_register(app, train_ppo, "train-ppo")
_register(app, serve)
app.add_typer(user_app, name="user")
app.add_typer(token_app, name="token")
_register(app, backup)
_register(app, restore)
_register(app, simulate_study, "simulate-study")
_register(app, import_paper_data, "import-paper-data")
_register(app, analyze)
app.add_typer(participant_app, name="participant")
_register(app, train_bc, "train-bc")
_register(app, evaluate_bc, "evaluate-bc")
_register(app, replay_paper_data, "replay-paper-data")
app.add_typer(robot_app, name="robot")
app.add_typer(experiment_app, name="experiment")
