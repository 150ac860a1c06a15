"""A participant with every kind of record and distinctive values, to erase and then look for."""

from __future__ import annotations

import subprocess
from pathlib import Path
from typing import Any

from demoshape.client import ApiClient
from support.walk import walk

# Distinctive values: nothing else in the database holds these bytes.
DISTANCE = 1.2345678901234567
PAUSE_REASON = "fire alarm zq7731xv"
EXCLUSION_REASON = "answered for a friend kw9912pd"
DEMOGRAPHICS = {"age_bracket": "25-34", "gender": "quokka-unusual", "coding_experience": "none"}


def refusal(key: str, distinctive: bool) -> dict[str, Any]:
    return {
        "key": key,
        "landing_distance_m": DISTANCE if distinctive else 0.7,
        "robot_base_position_m": 0.4,
        "instruction": {"state": "familiarisation", "step_index": 0, "task": "forward"},
        "station": "station-1",
        "status": 412,
        "reason": "the session changed",
        "typed_at": "2026-01-01T10:00:00Z",
    }


def full_participant(
    api: ApiClient, study_id: int, seed: int, distinctive: bool = True
) -> dict[str, Any]:
    """A participant with every kind of record: demographics, a pause, throws, a refused
    entry, a briefing shown and the questionnaire, excluded from the analysis (with the
    distinctive values, or ordinary ones)."""
    demographics = DEMOGRAPHICS if distinctive else {"gender": "unstated"}
    participant: dict[str, Any] = api.enrol(study_id, demographics=demographics)
    pid = participant["id"]
    api.pause(pid, PAUSE_REASON if distinctive else "a break")
    api.resume(pid)
    first = api.submit_demonstration(pid, {"landing_distance_m": DISTANCE if distinctive else 0.5})
    api.correct_demonstration(
        pid, first["demonstration"]["id"], "typed wrong", {"landing_distance_m": 0.8}
    )
    recorded = api.raw.record_refused_entry(pid, refusal(f"queued-{seed}", distinctive))
    assert recorded.status_code == 201, recorded.text
    walk(api, pid, seed)
    active = next(s for s in api.session(pid)["steps"] if s["condition"] == "active")
    api.record_briefing(pid, active["index"])
    api.exclude_answer(pid, EXCLUSION_REASON if distinctive else "an ordinary reason")
    return participant


def holds(path: Path, needles: list[bytes]) -> list[bytes]:
    """The ``needles`` found in the file at ``path`` (none when there is no such file)."""
    # Read by another process: this one has the file open through SQLite, and closing a
    # descriptor of its own would drop SQLite's locks on it.
    if not path.exists():
        return []
    data = subprocess.run(["cat", str(path)], capture_output=True, check=True).stdout
    return [needle for needle in needles if needle in data]
