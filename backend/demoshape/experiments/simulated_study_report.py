"""The analysis of a simulated study's export and its table (``simulate-study``'s output).

e_dev per task, natural vs active (§V-B.1; over two features, over the cells), and the
questionnaire, read from the JSON export alone, so that the analysis sees what an analyst
would: the study's stored throws, not the simulation's own record of them.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

from demoshape.analysis.real_world import (
    BALL_RADIUS,
    QuestionnaireResponse,
    analyse_deviation,
    analyse_questionnaire,
)
from demoshape.core import grid, targets
from demoshape.core.binning import Binning, OutsideRule


def _binning(feature: Mapping[str, Any]) -> Binning:
    return Binning(
        float(feature["low"]),
        float(feature["high"]),
        float(feature["interval"]),
        OutsideRule.IGNORE,
        tolerance=BALL_RADIUS,
    )


def _target(protocol: Mapping[str, Any], binning: Binning, lateral: Binning | None) -> list[int]:
    target = protocol["target"]
    if target["kind"] == "counts":
        return [int(c) for c in target["counts"]]
    horizon = int(protocol["demonstrations_per_block"])
    if lateral is not None:
        shape = (binning.n_bins, lateral.n_bins)
        return [int(c) for c in grid.target_counts(str(target["kind"]), shape, horizon)]
    probabilities = targets.named(str(target["kind"]), binning.n_bins)
    return [int(c) for c in targets.largest_remainder(probabilities, horizon)]


def _block_landings(
    participant: Mapping[str, Any], task: str, condition: str, two_features: bool
) -> list[float] | list[list[float]] | None:
    kept = [
        d
        for d in participant["demonstrations"]
        if d["phase"] == "block"
        and d["task"] == task
        and d["condition"] == condition
        and d["valid"]
        and d["voided_at"] is None
    ]
    if not kept:
        return None
    if two_features:
        return [[float(d["landing_distance_m"]), float(d["lateral_offset_m"])] for d in kept]
    return [float(d["landing_distance_m"]) for d in kept]


def analyse_export(export: Mapping[str, Any]) -> dict[str, Any]:
    """e_dev natural vs active per task (§V-B.1; over two features, over the cells) and the
    questionnaire, from a JSON export."""
    protocol = export["protocol"]["body"]
    binning = _binning(protocol["feature"])
    lateral = _binning(protocol["lateral"]) if protocol.get("lateral") else None
    target = _target(protocol, binning, lateral)
    tasks: dict[str, Any] = {}
    for task in protocol["tasks"]:
        landing: dict[str, dict[int, list[float] | list[list[float]]]] = {}
        for condition in protocol["conditions"]:
            for participant in export["participants"]:
                kept = _block_landings(participant, task["id"], condition, lateral is not None)
                if kept is not None:
                    landing.setdefault(condition, {})[int(participant["ordinal"])] = kept
        if landing:
            tasks[task["id"]] = analyse_deviation(landing, binning, target, lateral).as_dict()
    responses = [
        QuestionnaireResponse(
            participant=int(p["ordinal"]),
            first_condition=p["condition_order"][0],
            answers=p["questionnaire"]["answers"],
        )
        for p in export["participants"]
        if p["questionnaire"] is not None
    ]
    return {
        "tasks": tasks,
        "questionnaire": [item.as_dict() for item in analyse_questionnaire(responses)],
    }


def _cell(summary: Mapping[str, Any] | None) -> str:
    if summary is None:
        return "-"
    return f"{summary['mean']:.3f} ({summary['sd']:.3f}, n={summary['n']})"


def _number(value: float | None, digits: int) -> str:
    return "-" if value is None or not math.isfinite(value) else f"{value:.{digits}f}"


def _p_value(value: float | None) -> str:
    if value is not None and 0 <= value < 0.001:
        return "<.001"
    return _number(value, 3)


def render_table(result: Mapping[str, Any]) -> str:
    """The analysis table of a :func:`run_simulated_study` result, for the terminal."""
    lines = [
        f"study {result['study_id']}: {len(result['participants'])} simulated participants, "
        f"{result['demonstrations_submitted']} throws submitted, "
        f"{result['demonstrations_in_export']} in the export ({result['seconds']:.1f} s)",
        "e_dev (eq. 6), natural vs active: mean (population SD), paired t-test, Cohen's d",
        f"{'task':<10} {'natural':<24} {'active':<24} {'t':>7} {'df':>4} {'p':>8} {'d':>6}",
    ]
    for task, analysis in result["analysis"]["tasks"].items():
        summaries = analysis["summaries"]
        comparison = analysis["comparison"] or {}
        df = comparison.get("df")
        lines.append(
            f"{task:<10} {_cell(summaries.get('natural')):<24} "
            f"{_cell(summaries.get('active')):<24} {_number(comparison.get('t'), 2):>7} "
            f"{_number(df, 0):>4} {_p_value(comparison.get('p')):>8} "
            f"{_number(comparison.get('cohens_d'), 2):>6}"
        )
    return "\n".join(lines)
