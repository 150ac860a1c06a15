"""Figures of the real-world experiment (paper figure 6), as PNG.

Figure 6a: mean e_dev per condition with SD error bars; 6b: mean BC landing error per test
set and condition with SD error bars; 6c/6d: the landing distances of all demonstrations per
condition over the intervals, against the target.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from matplotlib.figure import Figure
from numpy.typing import ArrayLike

from demoshape.analysis.real_world import DeviationAnalysis
from demoshape.analysis.stats import summarise
from demoshape.core.binning import Binning

_COLOURS = {"natural": "tab:orange", "active": "tab:blue"}


def _save(fig: Figure, path: Path) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def landing_histogram(
    condition: str, distances: ArrayLike, binning: Binning, target: ArrayLike, path: Path
) -> Path:
    """Figure 6c/6d: demonstrations per interval (all participants) and the summed target."""
    values = np.asarray(distances, dtype=np.float64)
    counts = binning.counts(values)
    goal = np.asarray(target, dtype=np.float64)
    fig, ax = plt.subplots(figsize=(5.0, 3.6))
    ax.bar(
        binning.centres,
        counts,
        width=0.9 * binning.width,
        color=_COLOURS.get(condition, "tab:gray"),
        label=f"{condition} ({values.size} throws)",
    )
    ax.step(binning.edges, np.append(goal, goal[-1]), where="post", color="black", label="target")
    ax.set_xticks(binning.edges)
    ax.set_xlabel("landing distance (m)")
    ax.set_ylabel("demonstrations")
    ax.set_title(f"Landing distances, {condition} collection")
    ax.legend(fontsize=8)
    return _save(fig, path)


def deviation_bars(analysis: DeviationAnalysis, path: Path) -> Path:
    """Figure 6a: mean e_dev per condition, error bars one population SD."""
    names = [c.value for c in analysis.summaries]
    summaries = list(analysis.summaries.values())
    fig, ax = plt.subplots(figsize=(3.6, 3.6))
    ax.bar(
        names,
        [s.mean for s in summaries],
        yerr=[s.sd for s in summaries],
        capsize=5,
        color=[_COLOURS.get(n, "tab:gray") for n in names],
    )
    ax.set_ylabel("distribution deviation $e_{dev}$")
    ax.set_title("Distribution deviation (fig. 6a)")
    return _save(fig, path)


def landing_error_bars(errors: Mapping[str, Mapping[str, ArrayLike]], path: Path) -> Path:
    """Figure 6b: mean landing error e_dist per test set and condition, error bars one SD."""
    sets = list(errors)
    conditions = sorted({c for per in errors.values() for c in per}, reverse=True)
    width = 0.8 / max(1, len(conditions))
    fig, ax = plt.subplots(figsize=(1.6 + 2.2 * len(sets), 3.6))
    x = np.arange(len(sets))
    for i, condition in enumerate(conditions):
        stats = [summarise(errors[s][condition]) if condition in errors[s] else None for s in sets]
        ax.bar(
            x + (i - (len(conditions) - 1) / 2) * width,
            [np.nan if s is None else s.mean for s in stats],
            width,
            yerr=[0.0 if s is None else s.sd for s in stats],
            capsize=4,
            color=_COLOURS.get(condition, "tab:gray"),
            label=condition,
        )
    ax.set_xticks(x, sets)
    ax.set_ylabel("landing error $e_{dist}$ (m)")
    ax.set_title("BC landing error (fig. 6b)")
    ax.legend(fontsize=8)
    return _save(fig, path)
