"""The ``demoshape`` command line: thin wrappers over planning, study and analysis.

Every command validates its arguments up front; a bad argument prints one line to stderr and
exits with code 2. ``--json`` prints machine-readable results on stdout. The commands live in
one module per area (:mod:`.method`, :mod:`.server`, :mod:`.accounts`, :mod:`.study`,
:mod:`.learning`) and are
registered here, in the order ``demoshape --help`` lists them. Each command imports what it
wraps inside its body, so that ``--help`` answers without loading the planners, torch, the
store or the web stack; the price is that a broken dependency shows only when a command that
needs it runs.
"""

from __future__ import annotations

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
from demoshape.cli.learning import evaluate_bc, train_bc
from demoshape.cli.method import simulate, solve, train_ppo
from demoshape.cli.server import backup, restore, serve
from demoshape.cli.study import analyze, import_paper_data, participant_erase, simulate_study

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


token_app = typer.Typer(help="API tokens for scripts (Authorization: Bearer <token>).")
token_app.command("create")(token_create)
token_app.command("list")(token_list)
token_app.command("revoke")(token_revoke)
user_app = typer.Typer(help="Accounts: admins and experimenters.")
user_app.command("add")(user_add)
user_app.command("list")(user_list)
user_app.command("passwd")(user_passwd)
user_app.command("remove")(user_remove)
participant_app = typer.Typer(help="A participant's data: erasure on their request.")
participant_app.command("erase")(participant_erase)

app.command()(solve)
app.command()(simulate)
app.command("train-ppo")(train_ppo)
app.command()(serve)
app.add_typer(user_app, name="user")
app.add_typer(token_app, name="token")
app.command()(backup)
app.command()(restore)
app.command("simulate-study")(simulate_study)
app.command("import-paper-data")(import_paper_data)
app.command()(analyze)
app.add_typer(participant_app, name="participant")
app.command("train-bc")(train_bc)
app.command("evaluate-bc")(evaluate_bc)
