"""``replay-paper-data``: the paper's recorded throws replayed in the simulator (§IV-B).

Every throw of the main participants (both conditions; the pilots are not part of the
analysis) is thrown in pybullet with the task's calibrated throw
(:mod:`demoshape.sim.tasks`), and the simulated landings are compared with the measured ones.
With cross-validation the release model is also refitted once per participant on the other
participants and that participant's throws replayed with it (about 20 s a task): the fidelity
a calibration has on a teacher it has not seen.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np

from demoshape.analysis.paper_data import read_paper_data
from demoshape.services.paper_import import task_folder
from demoshape.sim.replay import RecordedThrow, cross_validated_replay, fidelity, replay
from demoshape.sim.tasks import calibration


def recorded_throws(path: Path, task: str) -> list[RecordedThrow]:
    """The main participants' throws of ``task`` under ``path`` (the data or a task folder)."""
    dataset = read_paper_data(task_folder(path, task))
    return [
        RecordedThrow(p.participant, d.joints, d.landing_distance)
        for condition in ("natural", "active")
        for p in dataset.condition(condition)
        for d in p.demonstrations
    ]


def replay_report(path: Path, task: str, *, cross_validate: bool = False) -> dict[str, Any]:
    """The replay's fidelity (``throws``, means, ``mae_m``, ``correlation``, ``negative``),
    the calibration it used and, when asked, the cross-validated fidelity."""
    entry = calibration(task)
    throws = recorded_throws(path, task)
    if len(throws) < 2:
        raise ValueError(f"{path} holds fewer than two recorded {task} throws")
    measured = np.array([t.landing_distance_m for t in throws])
    release = entry.config.release
    report: dict[str, Any] = {
        "task": task,
        **fidelity(measured, replay(throws, entry.config)).as_dict(),
        "calibration": {
            "period_s": release.period_s,
            "push_speed_m_s": release.push_speed_m_s,
            "elevation_deg": math.degrees(release.elevation_rad),
            "direction": release.direction,
            "release_rule": str(release.rule),
        },
        "participants": len({t.participant for t in throws}),
    }
    if cross_validate:
        simulated = cross_validated_replay(throws, entry.config)
        report["cross_validated"] = fidelity(measured, simulated).as_dict()
    return report
