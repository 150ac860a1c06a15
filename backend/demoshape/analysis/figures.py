"""Figures of the simulated-collection experiment (paper figures 3, 4 and 5), as PNG."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from matplotlib.figure import Figure

from demoshape.analysis.simulated_collection import (
    SENSITIVITY_SIGMAS,
    TargetResult,
    Trials,
    counts_of,
)
from demoshape.analysis.stats import Summary
from demoshape.planning.problem import CollectionProblem


def paper_figures(
    results: list[TargetResult], sweep: dict[str, dict[float, Summary]], path: Path
) -> None:
    """Figure 3 (mean e_dev, natural vs active), 4 (one trial's distributions), 5 (sweep)."""
    fig, axes = plt.subplots(2, len(results), figsize=(4.2 * len(results), 7.5))
    for col, result in enumerate(results):
        ax = axes[0, col]
        n = result.problem.n_bins
        x = np.arange(n) + 0.5
        width = 0.4
        ax.bar(x - width / 2, counts_of(result.natural.positions[0], n), width, label="natural")
        ax.bar(x + width / 2, counts_of(result.active.positions[0], n), width, label="active")
        ax.step(
            np.arange(n + 1),
            np.append(result.problem.target, result.problem.target[-1]),
            where="post",
            color="black",
            label="target",
        )
        ax.set_title(f"{result.kind}: one trial (fig. 4)")
        ax.set_xlabel("normalised feature")
        ax.set_ylabel("demonstrations")
        ax.legend(fontsize=8)
    ax = axes[1, 0]
    kinds = [r.kind for r in results]
    positions = np.arange(len(kinds))
    for offset, label, pick in ((-0.2, "natural", "natural"), (0.2, "active", "active")):
        summaries = [getattr(r, pick).summary() for r in results]
        ax.bar(
            positions + offset,
            [s.mean for s in summaries],
            0.4,
            yerr=[s.sd for s in summaries],
            capsize=4,
            label=label,
        )
    ax.set_xticks(positions, kinds)
    ax.set_ylabel("mean e_dev")
    ax.set_title("distribution deviation (fig. 3)")
    ax.legend()
    ax = axes[1, 1]
    for kind, by_sigma in sweep.items():
        ax.errorbar(
            SENSITIVITY_SIGMAS,
            [by_sigma[s].mean for s in SENSITIVITY_SIGMAS],
            yerr=[by_sigma[s].sd for s in SENSITIVITY_SIGMAS],
            marker="o",
            capsize=3,
            label=kind,
        )
    ax.set_xlabel("transition sd sigma_d")
    ax.set_ylabel("mean e_dev (active)")
    ax.set_title("sensitivity (fig. 5)")
    ax.legend()
    for extra in axes[1, 2:]:
        extra.axis("off")
    fig.tight_layout()
    _save(fig, path)


def planner_figure(name: str, problem: CollectionProblem, trials: Trials, path: Path) -> None:
    """All collected positions of one planner against the target, and its e_dev per trial."""
    fig, (left, right) = plt.subplots(1, 2, figsize=(10, 4))
    n = problem.n_bins
    total = np.sum([counts_of(p, n) for p in trials.positions], axis=0)
    left.bar(np.arange(n) + 0.5, total / len(trials.positions), 0.8, label=name)
    left.step(
        np.arange(n + 1),
        np.append(problem.target, problem.target[-1]),
        where="post",
        color="black",
        label="target",
    )
    left.set_xlabel("normalised feature")
    left.set_ylabel("mean demonstrations per trial")
    left.legend()
    right.hist(trials.deviations, bins=15)
    right.set_xlabel("e_dev")
    right.set_ylabel("trials")
    fig.tight_layout()
    _save(fig, path)


def _save(fig: Figure, path: Path) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)
