"""The ``demoshape`` command line: thin wrappers over planning, study and analysis.

Every command validates its arguments up front; a bad argument prints one line to stderr and
exits with code 2. ``--json`` prints machine-readable results on stdout.
"""

from __future__ import annotations

import json
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Annotated, Any

import typer

from demoshape.core import targets
from demoshape.planning.problem import CollectionProblem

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


class UsageFailure(Exception):
    """A bad argument: reported on one line, exit code 2."""


@contextmanager
def _usage_errors() -> Iterator[None]:
    try:
        yield
    except (UsageFailure, ValueError) as exc:
        typer.echo(f"error: {exc}", err=True)
        raise typer.Exit(code=2) from None


def _emit(result: dict[str, Any], as_json: bool, render: Callable[[dict[str, Any]], str]) -> None:
    typer.echo(json.dumps(result, indent=2) if as_json else render(result))


BinsOption = Annotated[int, typer.Option("--bins", help="Number of intervals N.")]
HorizonOption = Annotated[
    int | None,
    typer.Option(
        "--horizon", help="Demonstrations per episode T (default: the counts' sum, else 2N)."
    ),
]
SigmaOption = Annotated[float, typer.Option("--sigma", help="Transition sd sigma_d (eq. 4).")]
TargetOption = Annotated[
    str | None, typer.Option("--target", help="uniform, normal or bimodal (default uniform).")
]
CountsOption = Annotated[
    str | None, typer.Option("--target-counts", help="Comma-separated target counts c1,..,cN.")
]
JsonOption = Annotated[bool, typer.Option("--json", help="Print JSON on stdout.")]


def build_problem(
    bins: int, horizon: int | None, sigma: float, target: str | None, target_counts: str | None
) -> CollectionProblem:
    """The MDP parameters from the shared CLI options (see the module docstring for errors)."""
    if bins < 1:
        raise UsageFailure("--bins must be at least 1")
    if not sigma > 0:
        raise UsageFailure("--sigma must be positive")
    if target is not None and target_counts is not None:
        raise UsageFailure("give either --target or --target-counts, not both")
    if target_counts is not None:
        try:
            values = [float(part) for part in target_counts.split(",")]
        except ValueError:
            raise UsageFailure("--target-counts must be comma-separated whole numbers") from None
        counts = targets.validated_counts(values, bins)
        if horizon is not None and int(counts.sum()) != horizon:
            raise UsageFailure(
                f"--target-counts sum to {int(counts.sum())}, but --horizon is {horizon}"
            )
        return CollectionProblem(tuple(int(c) for c in counts), sigma)
    horizon = 2 * bins if horizon is None else horizon
    if horizon < 1:
        raise UsageFailure("--horizon must be at least 1")
    probabilities = targets.named(target or "uniform", bins)
    counts = targets.largest_remainder(probabilities, horizon)
    return CollectionProblem(tuple(int(c) for c in counts), sigma)


@app.command()
def solve(
    bins: BinsOption = 6,
    horizon: HorizonOption = None,
    sigma: SigmaOption = 0.5,
    target: TargetOption = None,
    target_counts: CountsOption = None,
    objective: Annotated[
        str, typer.Option("--objective", help="deviation (expected e_dev) or paper (eq. 5).")
    ] = "deviation",
    out: Annotated[Path | None, typer.Option("--out", help="Write the policy file here.")] = None,
    as_json: JsonOption = False,
) -> None:
    """Solve the optimal collection policy exactly by backward induction."""
    from demoshape.planning.exact import Objective, solve as solve_exact

    with _usage_errors():
        if objective not in {o.value for o in Objective}:
            raise UsageFailure("--objective must be 'deviation' or 'paper'")
        problem = build_problem(bins, horizon, sigma, target, target_counts)
        policy = solve_exact(problem, objective)
    result: dict[str, Any] = {
        "problem": problem.describe(),
        "objective": policy.objective.value,
        "expected_deviation": policy.expected_deviation,
        "expected_return": policy.expected_return,
        "states": policy.states,
        "seconds": policy.seconds,
    }
    if out is not None:
        result["checksum"] = policy.save(out)
        result["file"] = str(out)
    _emit(
        result,
        as_json,
        lambda r: (
            f"solved {r['states']} states in {r['seconds']:.2f} s: expected e_dev "
            f"{r['expected_deviation']:.6f}, expected return {r['expected_return']:.6f}"
            + (f"\npolicy written to {r['file']}" if "file" in r else "")
        ),
    )


def main() -> None:
    """Entry point of the console script."""
    app()
