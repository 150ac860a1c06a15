"""The station-load benchmark's lines: a run's (or pooled runs') percentiles and costs."""

from __future__ import annotations

import os
import statistics
from typing import Any


def percentile(sorted_ms: list[float], q: float) -> float:
    """Nearest-rank percentile of sorted values (as benchmarks/api_roundtrip.py)."""
    return sorted_ms[min(len(sorted_ms) - 1, round(q * (len(sorted_ms) - 1)))]


def summary(timings: list[float]) -> dict[str, float]:
    """The median, the p99 and the maximum of ``timings``."""
    ordered = sorted(timings)
    return {
        "p50_ms": statistics.median(ordered),
        "p99_ms": percentile(ordered, 0.99),
        "max_ms": ordered[-1],
    }


def describe(database: str, stations: int, pace_s: float, result: dict[str, Any]) -> dict[str, Any]:
    """One run's (or the pooled runs') line: its setting, percentiles and costs."""
    line = {
        "database": database,
        "stations": stations,
        "pace_s": pace_s,
        "submissions": result["submissions"],
        "load": round(os.getloadavg()[0], 1),
    } | summary(result["timings"])
    for key in (
        "familiarisation_submissions",
        "reconnects",
        "wall_s",
        "server_cpu_s",
        "first_blocks",
        "viz_frames",
        "viz_bytes",
    ):
        if key in result:
            line[key] = result[key]
    if "wall_s" in result:
        line["throughput_per_s"] = result["submissions"] / result["wall_s"]
    if "server_cpu_s" in result:
        # Per submission when back to back; paced, idle time's background work is in it too.
        line["server_cpu_ms_per_submission"] = 1000 * result["server_cpu_s"] / result["submissions"]
        line["server_cpu_percent"] = 100 * result["server_cpu_s"] / result["wall_s"]
        # Runnable but not running: the share of the round trips that other jobs took.
        waited = result["server_run_queue_s"]
        line["server_run_queue_ms_per_submission"] = 1000 * waited / result["submissions"]
    return line


def render(line: dict[str, Any]) -> str:
    """``line`` as one line of text."""
    pace = "back-to-back" if line["pace_s"] == 0 else f"pace={line['pace_s']:g}s"
    if "viz" in line:
        pace += f" viz={line['viz']}"
    if "workers" in line:
        pace += f" workers={line['workers']}"
    text = (
        f"{line['database']} stations={line['stations']} {pace} submissions={line['submissions']} "
    )
    text += (
        f"(familiarisation {line['familiarisation_submissions']}, first blocks "
        f"{line['first_blocks']}, reconnects {line['reconnects']}) wall={line['wall_s']:.1f}s "
        f"throughput={line['throughput_per_s']:.1f}/s "
        f"server-cpu={line['server_cpu_ms_per_submission']:.1f}ms/submission "
        f"({line['server_cpu_percent']:.0f}% of a core) "
        f"waiting-for-cpu={line['server_run_queue_ms_per_submission']:.1f}ms/submission "
    )
    if "viz_frames" in line:
        text += f"viz-page={line['viz_frames']} frames/{line['viz_bytes'] / 1e3:.0f}kB "
    return text + (
        f"load={line['load']} p50={line['p50_ms']:.1f}ms p99={line['p99_ms']:.1f}ms "
        f"max={line['max_ms']:.1f}ms"
    )
