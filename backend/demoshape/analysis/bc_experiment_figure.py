"""The figure of ``demoshape experiment bc``: mean e_dist per seed, natural vs active, as PNG."""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

from demoshape.analysis.bc_experiment_stats import PAPER


def bc_experiment_figure(result: Mapping[str, Any], path: Path) -> Path:
    """One panel per test set: each seed's mean e_dist natural and active joined by a line,
    and the paper's real-robot means as black crosses."""
    names = list(result["over_seeds"])
    fig, axes = plt.subplots(1, len(names), figsize=(4.5 * len(names), 4.0), squeeze=False)
    paper = PAPER.get(str(result["task"]), {})
    for ax, name in zip(axes[0], names, strict=True):
        for seed in result["per_seed"]:
            row = seed["test_sets"][name]
            ax.plot(
                [0, 1],
                [row["natural_mean"], row["active_mean"]],
                marker="o",
                alpha=0.7,
                label=f"seed {seed['seed']}",
            )
        if name in paper:
            ax.plot(
                [0, 1],
                [paper[name]["natural"][0], paper[name]["active"][0]],
                "kx--",
                markersize=10,
                label="paper (real robot)",
            )
        ax.set_xticks([0, 1], ["natural", "active"])
        ax.set_xlim(-0.3, 1.3)
        ax.set_ylabel("mean e_dist (m)")
        ax.set_title(f"{result['task']}: {name} test set")
        ax.legend(fontsize="small")
    fig.tight_layout()
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path
