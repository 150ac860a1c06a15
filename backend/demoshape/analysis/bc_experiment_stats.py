"""The in-silico Q2 table: landing errors of BC natural vs active, per seed and over seeds.

Per seed and test set, the table of §V-B.2: e_dist natural and active as M (SD) (population
SD, as the paper's tables), the paired t-test over the target areas and the effect sizes
d_z and d_av (:func:`~demoshape.analysis.stats.cohens_dz`, ``cohens_dav``) beside the paper's
d (:func:`~demoshape.analysis.stats.cohens_d`). Over seeds, each number's mean and sample SD.
The paper's own numbers (real robot, §V-B.2) are kept here to print beside them.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from demoshape.analysis.stats import cohens_dav, cohens_dz, paired, summarise

METRICS = ("natural_mean", "active_mean", "difference", "t", "p", "d_z", "d_av", "d")
"""The per-seed numbers summarised over seeds."""

PAPER: dict[str, dict[str, dict[str, Any]]] = {
    "forward": {
        "overall": {"natural": (0.611, 0.199), "active": (0.556, 0.263), "t": 1.199, "df": 17,
                    "p": "0.247", "d": None},
        "unseen": {"natural": (0.319, 0.169), "active": (0.216, 0.103), "t": 3.127, "df": 18,
                   "p": "< .05", "d": 0.72},
    },
    "backward": {
        "overall": {"natural": (0.579, 0.406), "active": (0.445, 0.217), "t": 2.430, "df": 17,
                    "p": "< .05", "d": 0.40},
        "unseen": {"natural": (1.131, 0.145), "active": (0.778, 0.111), "t": 24.36, "df": 18,
                   "p": "< .001", "d": 2.65},
    },
}  # fmt: skip
"""The paper's e_dist results on the real robot (§V-B.2): M (SD), t(df), p, Cohen's d."""


def _finite(value: float) -> float | None:
    return None if math.isnan(value) else float(value)


def paired_row(natural: ArrayLike, active: ArrayLike) -> dict[str, Any]:
    """One seed's row of one test set: M (SD) per condition, t, df, p, d_z, d_av, d."""
    a = np.asarray(natural, dtype=np.float64)
    b = np.asarray(active, dtype=np.float64)
    comparison = paired(a, b)
    first, second = summarise(a), summarise(b)
    return {
        "natural": first.as_dict(),
        "active": second.as_dict(),
        "natural_mean": first.mean,
        "active_mean": second.mean,
        "difference": first.mean - second.mean,
        "t": _finite(comparison.t),
        "df": comparison.df,
        "p": _finite(comparison.p),
        "d_z": _finite(cohens_dz(a, b)),
        "d_av": _finite(cohens_dav(a, b)),
        "d": _finite(comparison.cohens_d),
    }


def over_seeds(rows: Sequence[Mapping[str, Any]]) -> dict[str, Any]:
    """Mean and sample SD over seeds of each of :data:`METRICS` (SD null for one seed), and
    how many seeds found active significantly better (p < .05, lower mean e_dist)."""
    if not rows:
        raise ValueError("no seeds to summarise")
    spread: dict[str, Any] = {"seeds": len(rows)}
    for metric in METRICS:
        values = np.array([r[metric] for r in rows if r[metric] is not None], dtype=np.float64)
        spread[metric] = {
            "mean": float(values.mean()) if values.size else None,
            "sd": float(values.std(ddof=1)) if values.size > 1 else None,
            "min": float(values.min()) if values.size else None,
            "max": float(values.max()) if values.size else None,
        }
    spread["active_better_significant"] = sum(
        1 for r in rows if r["p"] is not None and r["p"] < 0.05 and r["difference"] > 0
    )
    return spread


def _number(value: float | None, digits: int = 3) -> str:
    return "-" if value is None else f"{value:.{digits}f}"


def _p(value: float | None) -> str:
    if value is None:
        return "-"
    return "< .001" if value < 0.001 else f"{value:.3f}"


def _spread(cell: Mapping[str, Any], digits: int = 3) -> str:
    sd = "" if cell["sd"] is None else f" ± {cell['sd']:.{digits}f}"
    return f"{_number(cell['mean'], digits)}{sd}"


def table_lines(result: Mapping[str, Any]) -> list[str]:
    """Markdown rows: per test set, each seed, the mean ± SD over seeds and the paper's."""
    lines = [
        "| test set | seed | natural M (SD) | active M (SD) | t (df) | p | d_z | d_av | d |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    paper = PAPER.get(str(result["task"]), {})
    for name, spread in result["over_seeds"].items():
        for seed in result["per_seed"]:
            r = seed["test_sets"][name]
            lines.append(
                f"| {name} | {seed['seed']} | {r['natural']['mean']:.3f} ({r['natural']['sd']:.3f})"
                f" | {r['active']['mean']:.3f} ({r['active']['sd']:.3f}) | {_number(r['t'], 2)}"
                f" ({r['df']:.0f}) | {_p(r['p'])} | {_number(r['d_z'], 2)} |"
                f" {_number(r['d_av'], 2)} | {_number(r['d'], 2)} |"
            )
        lines.append(
            f"| {name} | mean ± SD over {spread['seeds']} | {_spread(spread['natural_mean'])}"
            f" | {_spread(spread['active_mean'])} | {_spread(spread['t'], 2)} |"
            f" {_spread(spread['p'])} | {_spread(spread['d_z'], 2)} |"
            f" {_spread(spread['d_av'], 2)} | {_spread(spread['d'], 2)} |"
        )
        if name in paper:
            ref = paper[name]
            (nm, ns), (am, asd) = ref["natural"], ref["active"]
            lines.append(
                f"| {name} | paper (real robot) | {nm:.3f} ({ns:.3f}) | {am:.3f} ({asd:.3f}) |"
                f" {ref['t']} ({ref['df']}) | {ref['p']} | - | - | {_number(ref['d'], 2)} |"
            )
    return lines


def render_report(result: Mapping[str, Any]) -> str:
    """The Markdown report of a ``demoshape experiment bc`` run."""
    population = result["population"]
    assumed = result["assumptions"]
    collection = [
        f"- seed {s['seed']}: e_dev natural {s['e_dev']['natural']:.3f}, active "
        f"{s['e_dev']['active']:.3f} (mean over teachers)"
        for s in result["per_seed"]
    ]
    lines = [
        f"# In-silico Q2: BC natural vs active, {result['task']} task",
        "",
        f"{len(result['per_seed'])} seeds x {result['teachers']} simulated teachers x "
        f"{result['demonstrations_per_block']} demonstrations per condition; BC "
        f"{result['epochs']} epochs; {result['seconds']:.0f} s in all.",
        "",
        f"Teachers: preferred distance ~ N({population['preferred_mean_m']:.3f}, "
        f"{population['preferred_sd_m']:.3f}) m, natural spread ~ LogNormal("
        f"{population['spread_log_mean']:.3f}, {population['spread_log_sd']:.3f}) m capped at "
        f"{population['spread_max_m']:.3f} m (fitted to {population['participants']} "
        "participants' natural landings); under guidance a bias ~ N(0, "
        f"{assumed['bias_sd']}^2) and a spread ~ U{tuple(assumed['sigma_range'])}"
        " in interval units (assumed: the data holds no instructed intervals).",
        "",
        "e_dist = |x_targ - x_real| (m): M (population SD) over the target areas, paired "
        "t-test natural - active, d_z and d_av (Lakens 2013), d = the paper's (mean "
        "difference over the RMS of the two sample SDs).",
        "",
        *table_lines(result),
        "",
        "Collected data (Q1 check):",
        "",
        *collection,
        "",
    ]
    return "\n".join(lines)
