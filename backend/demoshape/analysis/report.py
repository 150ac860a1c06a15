"""Markdown report of the real-world experiment with its figures (paper §V-B, figure 6)."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np
from numpy.typing import ArrayLike, NDArray

from demoshape.analysis.paper_data import Condition
from demoshape.analysis.real_world import (
    PAPER_BINNING,
    ConditionKey,
    DeviationAnalysis,
    ItemComparison,
    analyse_deviation,
    uniform_target,
)
from demoshape.analysis.real_world_figures import (
    deviation_bars,
    landing_error_bars,
    landing_histogram,
)
from demoshape.analysis.stats import Comparison, paired, summarise
from demoshape.core.binning import Binning

REPORT_NAME = "report.md"


def _p(p: float) -> str:
    return "p < .001" if p < 0.001 else f"p = {p:.3f}"


def _test(comparison: Comparison | None, paired_test: bool) -> str:
    if comparison is None:
        return "no test (fewer than two values per group)"
    kind = "paired" if paired_test else "independent"
    d = "n/a" if np.isnan(comparison.cohens_d) else f"{comparison.cohens_d:.2f}"
    return f"{kind} t({comparison.df:g}) = {comparison.t:.2f}, {_p(comparison.p)}, Cohen's d = {d}"


def _deviation_section(analysis: DeviationAnalysis) -> list[str]:
    b = analysis.binning
    lines = [
        "## Distribution deviation (eq. 6, fig. 6a)",
        "",
        f"Intervals: [{b.low:g} m, {b.high:g} m] in {b.n_bins} left-closed intervals of "
        f"{b.width:g} m (top edge in the last); throws within {b.tolerance:g} m of the valid "
        f"range count in the edge interval, throws further out in none; edge rule {b.edge}.",
        "SD is the population SD; Cohen's d is the mean difference over the RMS of the two "
        "sample SDs.",
        "",
        "| condition | n | M | SD | throws in no interval |",
        "|---|---|---|---|---|",
    ]
    for condition, s in analysis.summaries.items():
        lines.append(
            f"| {condition.value} | {s.n} | {s.mean:.3f} | {s.sd:.3f} | "
            f"{analysis.uncounted[condition]} |"
        )
    lines += [
        "",
        f"Natural vs active over {len(analysis.paired_participants)} participants: "
        f"{_test(analysis.comparison, paired_test=True)}.",
        "",
        "![e_dev](deviation.png)",
        "",
    ]
    return lines


def _histogram_section(
    directory: Path,
    landing: Mapping[ConditionKey, Mapping[int, ArrayLike]],
    binning: Binning,
    target: ArrayLike | None,
) -> list[str]:
    lines = ["## Landing distances of all demonstrations (fig. 6c/6d)", ""]
    for condition, blocks in landing.items():
        name = Condition(condition).value
        arrays: list[NDArray[np.float64]] = [
            np.asarray(v, dtype=np.float64) for v in blocks.values()
        ]
        per_block = (uniform_target(binning, a.size) if target is None else target for a in arrays)
        total = sum((np.asarray(t, dtype=np.float64) for t in per_block), np.zeros(binning.n_bins))
        landing_histogram(
            name, np.concatenate(arrays), binning, total, directory / f"landing_{name}.png"
        )
        lines += [f"![{name}](landing_{name}.png)", ""]
    return lines


def _questionnaire_section(items: Sequence[ItemComparison]) -> list[str]:
    lines = [
        "## Questionnaire (by the condition met first)",
        "",
        "| item | natural first M (SD) | active first M (SD) | test (natural - active) |",
        "|---|---|---|---|",
    ]
    for item in items:
        cells = [
            f"{s.mean:.3f} ({s.sd:.3f}), n = {s.n}" if (s := item.summaries.get(c)) else "-"
            for c in Condition
        ]
        lines.append(f"| {item.item} | {cells[0]} | {cells[1]} | {_test(item.comparison, False)} |")
    return [*lines, ""]


def _landing_error_section(errors: Mapping[str, Mapping[str, ArrayLike]]) -> list[str]:
    lines = [
        "## Behavioural cloning: landing error e_dist = |x_targ - x_real| (fig. 6b)",
        "",
        "| test set | condition | n | M (m) | SD (m) |",
        "|---|---|---|---|---|",
    ]
    tests = []
    for name, per in errors.items():
        for condition, values in per.items():
            s = summarise(values)
            lines.append(f"| {name} | {condition} | {s.n} | {s.mean:.3f} | {s.sd:.3f} |")
        if {"natural", "active"} <= set(per):
            comparison = paired(per["natural"], per["active"])
            tests.append(f"- {name}: natural vs active, {_test(comparison, paired_test=True)}.")
    return [*lines, "", *tests, "", "![e_dist](landing_error.png)", ""]


def write_report(
    directory: Path,
    landing: Mapping[ConditionKey, Mapping[int, ArrayLike]],
    *,
    binning: Binning = PAPER_BINNING,
    target: ArrayLike | None = None,
    questionnaire: Sequence[ItemComparison] = (),
    landing_errors: Mapping[str, Mapping[str, ArrayLike]] | None = None,
    title: str = "Real-world data collection",
) -> Path:
    """Write ``report.md`` and its PNG figures to ``directory``; returns the report's path.

    ``landing`` maps a condition to each participant's landing distances (§V-B.1), with
    ``target`` the counts per interval of one block (default: uniform over the block);
    ``landing_errors`` maps a BC test set to each condition's e_dist per target (§V-B.2).
    """
    directory = Path(directory)
    directory.mkdir(parents=True, exist_ok=True)
    analysis = analyse_deviation(landing, binning, target)
    deviation_bars(analysis, directory / "deviation.png")
    lines = [f"# {title}", "", *_deviation_section(analysis)]
    lines += _histogram_section(directory, landing, binning, target)
    if questionnaire:
        lines += _questionnaire_section(questionnaire)
    if landing_errors:
        landing_error_bars(landing_errors, directory / "landing_error.png")
        lines += _landing_error_section(landing_errors)
    path = directory / REPORT_NAME
    path.write_text("\n".join(lines), encoding="utf-8")
    return path
