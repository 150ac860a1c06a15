"""The collection problem's options, shared by ``solve``, ``train-ppo`` and ``simulate``.

``--bins N`` (intervals of one feature) or ``--grid N1xN2`` (cells of two features, row-major),
``--horizon``, ``--sigma S`` (or ``S1,S2`` per grid axis), ``--target KIND`` (``K1,K2`` per grid
axis) or ``--target-counts``. :func:`build_problem` checks them and turns them into the MDP; a
bad one raises :class:`UsageError`. ``--sigma`` is text so that it can carry two numbers; the
price is that its type error is ours to word, not the option parser's.
"""

from __future__ import annotations

import math
import re
from typing import TYPE_CHECKING, Annotated

import typer

from demoshape.cli.shared import UsageError

if TYPE_CHECKING:
    from demoshape.core import grid as grids
    from demoshape.planning.problem import CollectionProblem

BinsOption = Annotated[
    int | None, typer.Option("--bins", help="Number of intervals N (one feature).")
]
GridOption = Annotated[
    str | None,
    typer.Option("--grid", help="N1xN2: two features' intervals, cells row-major (not --bins)."),
]
HorizonOption = Annotated[
    int | None,
    typer.Option(
        "--horizon", help="Demonstrations per episode T (default: the counts' sum, else 2N)."
    ),
]
SigmaOption = Annotated[
    str, typer.Option("--sigma", help="Transition sd sigma_d (eq. 4); S1,S2 per grid axis.")
]
TargetOption = Annotated[
    str | None,
    typer.Option(
        "--target", help="uniform, normal or bimodal (default uniform); K1,K2 per grid axis."
    ),
]
CountsOption = Annotated[
    str | None, typer.Option("--target-counts", help="Comma-separated target counts c1,..,cN.")
]

_GRID = re.compile(r"\s*(\d+)\s*[xX]\s*(\d+)\s*")


def parse_grid(text: str) -> grids.Shape:
    """``N1xN2`` as two whole numbers of at least 1."""
    match = _GRID.fullmatch(text)
    if match is None or min(int(match[1]), int(match[2])) < 1:
        raise UsageError(f"--grid must be N1xN2 with whole numbers of at least 1, got {text!r}")
    return int(match[1]), int(match[2])


def parse_sigmas(text: str, axes: int) -> tuple[float, ...]:
    """One positive number, or one per axis of a grid."""
    try:
        values = tuple(float(part) for part in text.split(","))
    except ValueError:
        raise UsageError(f"--sigma must be a positive number, got {text!r}") from None
    if len(values) > axes:
        raise UsageError("--sigma takes one number, or two (S1,S2) with --grid")
    if not all(math.isfinite(v) and v > 0 for v in values):
        raise UsageError("--sigma must be positive")
    return values


def resolve_shape(bins: int | None, grid: str | None, default_bins: int) -> grids.Shape | None:
    """The grid's shape, or ``None`` for ``bins`` intervals (checked; both at once refused)."""
    if grid is not None:
        if bins is not None:
            raise UsageError("give either --bins or --grid, not both")
        return parse_grid(grid)
    if (default_bins if bins is None else bins) < 1:
        raise UsageError("--bins must be at least 1")
    return None


def _counts(
    cells: int, shape: grids.Shape | None, horizon: int | None, target: str | None
) -> tuple[int, ...]:
    from demoshape.core import grid as grids
    from demoshape.core import targets

    horizon = 2 * cells if horizon is None else horizon
    if horizon < 1:
        raise UsageError("--horizon must be at least 1")
    kind = target or "uniform"
    if shape is None:
        return tuple(int(c) for c in targets.largest_remainder(targets.named(kind, cells), horizon))
    kinds = kind.split(",")
    if len(kinds) not in (1, 2):
        raise UsageError("--target takes one kind, or two (K1,K2) with --grid")
    per_axis = kinds[0] if len(kinds) == 1 else (kinds[0], kinds[1])
    return tuple(int(c) for c in grids.target_counts(per_axis, shape, horizon))


def build_problem(
    bins: int | None,
    horizon: int | None,
    sigma: str,
    target: str | None,
    target_counts: str | None,
    *,
    grid: str | None = None,
    default_bins: int = 6,
) -> CollectionProblem:
    """The MDP parameters from the shared CLI options (a bad one raises :class:`UsageError`)."""
    from demoshape.core import targets
    from demoshape.planning.problem import CollectionProblem

    shape = resolve_shape(bins, grid, default_bins)
    cells = (default_bins if bins is None else bins) if shape is None else shape[0] * shape[1]
    sigmas = parse_sigmas(sigma, 1 if shape is None else 2)
    if target is not None and target_counts is not None:
        raise UsageError("give either --target or --target-counts, not both")
    if target_counts is not None:
        try:
            values = [float(part) for part in target_counts.split(",")]
        except ValueError:
            raise UsageError("--target-counts must be comma-separated whole numbers") from None
        counts = tuple(int(c) for c in targets.validated_counts(values, cells))
        if horizon is not None and sum(counts) != horizon:
            raise UsageError(f"--target-counts sum to {sum(counts)}, but --horizon is {horizon}")
    else:
        counts = _counts(cells, shape, horizon, target)
    if shape is None:
        return CollectionProblem(counts, sigmas[0])
    return CollectionProblem(counts, sigmas[0], grid=shape, second_sigma=sigmas[-1])
