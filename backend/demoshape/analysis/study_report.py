"""Markdown reports of a stored study's analysis, one per task (paper §V-B, figure 6)."""

from __future__ import annotations

import shutil
import tempfile
from pathlib import Path

from demoshape.analysis.report import write_report
from demoshape.analysis.study_analysis import (
    StudyAnalysis,
    analysis_binning,
    landing_by_condition,
)


def write_study_reports(directory: Path, analysis: StudyAnalysis) -> list[Path]:
    """``directory/<task>/report.md`` with its PNG figures for every task with data.

    ``directory`` must not exist or be empty. The reports are written to a temporary sibling
    renamed to ``directory`` at the end, so it holds every report or is left as it was.
    Raises ``ValueError`` when ``directory`` is taken.
    """
    directory = Path(directory)
    if directory.exists() and (not directory.is_dir() or any(directory.iterdir())):
        raise ValueError(f"{directory} exists and is not an empty directory")
    data = analysis.data
    directory.parent.mkdir(parents=True, exist_ok=True)
    staging = Path(tempfile.mkdtemp(prefix=f".{directory.name}-", dir=directory.parent))
    written: list[Path] = []
    try:
        for entry in analysis.tasks:
            if entry.deviation is None:
                continue
            errors = None if analysis.bc is None else analysis.bc.get(entry.task)
            report = write_report(
                staging / entry.task,
                landing_by_condition(data, entry.task),
                binning=analysis_binning(data),
                target=data.target,
                questionnaire=analysis.questionnaire,
                landing_errors=errors,
                title=f"{data.name}: {entry.task} task",
            )
            written.append(directory / report.relative_to(staging))
        if directory.exists():
            directory.rmdir()
        staging.rename(directory)
    except BaseException:
        shutil.rmtree(staging, ignore_errors=True)
        raise
    return written
