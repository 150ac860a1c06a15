"""Drive one participant through a whole session over the API (used by several tests)."""

from __future__ import annotations

import random
from typing import Any

from demoshape.client import ApiClient, paths


def throw_for(instruction: dict[str, Any], rng: random.Random) -> float:
    """A plausible landing distance: aimed at the target interval when there is one."""
    bounds = instruction.get("target_interval_m")
    if bounds is not None:
        low, high = bounds
        return round(rng.uniform(low - 0.1, high + 0.1), 3)
    return round(rng.uniform(0.2, 1.6), 3)


def submit(api: ApiClient, pid: int, distance: float | None, key: str) -> dict[str, Any]:
    """Submit a throw with an idempotency key; asserts it was stored."""
    response = api.raw.submit_demonstration(
        pid, {"landing_distance_m": distance}, idempotency_key=key
    )
    assert response.status_code == 201, response.text
    body: dict[str, Any] = response.json()
    return body


def walk(
    api: ApiClient, pid: int, seed: int, until: str = "done", stop_after: int | None = None
) -> int:
    """Throw (answering the questionnaire) until the state is ``until``; returns throws made."""
    rng = random.Random(seed)
    throws = 0
    # A session of the paper's protocol takes about 60 throws; 1000 means it is stuck.
    limit = 1000 if stop_after is None else stop_after
    while throws < limit:
        session = api.session(pid)
        state = session["state"]
        if state in (until, "done"):
            break
        if state == "questionnaire":
            participant = api.participant(pid)
            token = paths.questionnaire_token(participant["questionnaire_url"])
            answers = {item: rng.randint(1, 5) for item in participant["questionnaire_order"]}
            response = api.raw.submit_questionnaire(token, answers)
            assert response.status_code == 201, response.text
            continue
        submit(api, pid, throw_for(session["next"], rng), f"{pid}-{throws}")
        throws += 1
    assert stop_after is not None or throws < limit, "the session never finished"
    return throws
